#include "localize/binary/binary_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "binary_test_util.h"

namespace slowmark::binary {
namespace {

TEST(BinaryMap, DefaultsPassCheck) { EXPECT_NO_THROW(BinaryMapOptions{}.Check()); }

TEST(BinaryMap, LikelihoodIsEquationFour) {
  // Per bit: l_o c_L^(1/K) on a match, l_o otherwise; product over K' bits = c_L^(m/K').
  const auto t = LikelihoodTable(2.0, 32);
  ASSERT_EQ(t.size(), 33u);
  EXPECT_DOUBLE_EQ(t[0], 1.0);
  EXPECT_DOUBLE_EQ(t[32], 2.0);
  EXPECT_NEAR(t[16], std::sqrt(2.0), 1e-12);
  for (int m = 1; m <= 32; ++m) EXPECT_NEAR(t[size_t(m)] / t[size_t(m) - 1], std::pow(2.0, 1.0 / 32), 1e-12);
}

TEST(BinaryMap, CompressBitsGathersMaskedBits) {
  EXPECT_EQ(CompressBits(0b101101, 0b111100), 0b1011u);
  EXPECT_EQ(CompressBits(~Code(0), 0xf0f0), 0xffu);
  EXPECT_EQ(CompressBits(0b1000, 0b1000), 1u);
}

TEST(BinaryMap, CellsHoldTheBitMajority) {
  BinaryMapOptions o;
  o.bits = 8;
  o.cell_size = 1.0;
  o.cell_margin = 0;
  // Three codes in the cell at (0.5, 0.5): bit 0 set in 2 of 3, bit 1 in 1 of 3.
  const std::vector<Code> codes = {0b01, 0b11, 0b01 ^ 0b01, 0xf0};
  const std::vector<Eigen::Vector2d> pos = {{0.2, 0.2}, {0.7, 0.4}, {0.5, 0.9}, {2.5, 0.5}};
  const BinaryMap map = BinaryMap::FromCells(codes, pos, o);
  const long c0 = map.CellAt(0.5, 0.5), c1 = map.CellAt(2.5, 0.5), empty = map.CellAt(1.5, 0.5);
  ASSERT_GE(c0, 0);
  EXPECT_EQ(map.code(size_t(c0)), 0b01u);
  EXPECT_EQ(map.code(size_t(c1)), 0xf0u);
  EXPECT_TRUE(map.known(size_t(c0)));
  EXPECT_FALSE(map.known(size_t(empty)));
  EXPECT_EQ(map.CellAt(-5, 0), -1);
  std::vector<int> hits;
  map.Retrieve(0xf1, 1, 1, &hits);  // distance 1 from the right cell
  EXPECT_EQ(hits, std::vector<int>{int(c1)});
}

TEST(BinaryMap, BitRemovalChangesRetrievalAndMemory) {
  BinaryMapOptions o;
  o.bits = 16;
  const std::vector<Code> codes = {0x00ff, 0xff00, 0x0ff0};
  const std::vector<Eigen::Vector2d> pos = {{0, 0}, {1, 0}, {2, 0}};
  BinaryMap map = BinaryMap::FromLocations(codes, pos, o);
  EXPECT_DOUBLE_EQ(map.id_spacing(), 1.0);
  EXPECT_DOUBLE_EQ(map.BytesPerPlace(), 2.0);
  std::vector<int> hits;
  map.Retrieve(0x00ff, 0, 1, &hits);
  EXPECT_EQ(hits, std::vector<int>{0});
  map.SetActiveMask(0x00f0);  // only bits 4..7: codes 0 and 2 look the same (0xf)
  EXPECT_EQ(map.active_bits(), 4);
  EXPECT_DOUBLE_EQ(map.BytesPerPlace(), 0.5);
  hits.clear();
  map.Retrieve(0x00f0, 0, 1, &hits);
  std::sort(hits.begin(), hits.end());
  EXPECT_EQ(hits, (std::vector<int>{0, 2}));
  EXPECT_THROW(map.SetActiveMask(0), UsageError);
}

TEST(BinaryMap, SaveLoadRoundTripIsBitExact) {
  std::mt19937_64 rng(6);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 300; ++i) {
    codes.push_back(rng() & LowMask(32));
    pos.emplace_back(std::cos(i * 0.05) * 5 + 0.001 * i, std::sin(i * 0.05) * 4);
  }
  for (const bool cells : {false, true}) {
    BinaryMapOptions o;
    BinaryMap map = cells ? BinaryMap::FromCells(codes, pos, o) : BinaryMap::FromLocations(codes, pos, o);
    map.SetActiveMask(0x0ff0ff0f);
    const auto dir = testing::TestDir(cells ? "cells" : "ids");
    ModelWriter w("map");
    map.Write(w, "map");
    w.Save(dir / "m");
    const BinaryMap loaded = BinaryMap::Read(ModelReader::Load(dir / "m"), "map");
    EXPECT_EQ(testing::Serialized(loaded, "map"), testing::Serialized(map, "map"));
    EXPECT_EQ(loaded.active_mask(), map.active_mask());
    EXPECT_EQ(loaded.kind(), map.kind());
    std::vector<int> a, b;
    map.Retrieve(codes[5], 3, 1, &a);
    loaded.Retrieve(codes[5], 3, 1, &b);
    EXPECT_EQ(a, b);
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace slowmark::binary
