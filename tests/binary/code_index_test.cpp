#include "localize/binary/code_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "binary_test_util.h"

namespace slowmark::binary {
namespace {

TEST(FlipMaskTable, CountsAreBinomial) {
  const FlipMaskTable t(32, 3);
  EXPECT_EQ(t.CountUpTo(0), 1u);
  EXPECT_EQ(t.CountUpTo(1), 33u);
  EXPECT_EQ(t.CountUpTo(2), 1u + 32 + 496);
  EXPECT_EQ(t.CountUpTo(3), 1u + 32 + 496 + 4960);
  for (size_t i = 0; i < t.masks().size(); ++i) {
    const int w = __builtin_popcountll(t.masks()[i]);
    EXPECT_LE(w, 3);
    if (i > 0) {
      EXPECT_GE(w, __builtin_popcountll(t.masks()[i - 1]));  // sorted by weight
    }
  }
}

TEST(CodeIndex, DefaultsPassCheck) { EXPECT_NO_THROW(CodeIndexOptions{}.Check()); }

TEST(CodeIndex, AddressIsEquationSixModS) {
  CodeIndexOptions o;
  o.bits = 16;
  o.table_bytes = 4 * 1000;  // 1000 bins, not a power of two
  const CodeIndex index(o);
  EXPECT_EQ(index.bins(), 1000);
  // c^1 = 1, c^3 = 1 -> a = 2^0 + 2^2 = 5; 12345 mod 1000 = 345.
  EXPECT_EQ(index.Address(0b101), 5);
  EXPECT_EQ(index.Address(12345), 345);
}

// Exactness against brute force, with tables much smaller than 2^K (collisions) and with
// duplicate codes (several landmarks per word).
TEST(CodeIndex, HammingBallLookupEqualsBruteForce) {
  for (const long table_bytes : {4L * 97, 4L * 4096, 8L << 20}) {
    for (const int bits : {8, 20, 32, 64}) {
      std::mt19937_64 rng(bits * 131 + table_bytes);
      CodeIndexOptions o;
      o.bits = bits;
      o.table_bytes = table_bytes;
      CodeIndex index(o);
      std::vector<Code> codes;
      const Code base = rng() & LowMask(bits);
      for (int i = 0; i < 3000; ++i) {
        // Clustered codes so that small balls are not empty, plus exact duplicates.
        Code c = i % 10 == 0 && !codes.empty() ? codes[rng() % codes.size()]
                                               : testing::FlipBits(base, bits, 0.08, rng);
        codes.push_back(c);
        index.Insert(c, i);
      }
      const FlipMaskTable masks(bits, 3);
      for (int q = 0; q < 40; ++q) {
        const Code query = testing::FlipBits(base, bits, 0.05, rng);
        for (int r = 0; r <= 3; ++r) {
          std::vector<int> got = index.Lookup(query, r, masks);
          std::vector<int> want = LinearScan(codes, query, r);
          // Nearest first.
          for (size_t k = 1; k < got.size(); ++k)
            ASSERT_LE(HammingDistance(codes[size_t(got[k - 1])], query),
                      HammingDistance(codes[size_t(got[k])], query));
          std::sort(got.begin(), got.end());
          ASSERT_EQ(got, want) << "bits " << bits << " S " << table_bytes << " r " << r;
        }
      }
    }
  }
}

TEST(CodeIndex, IterativeSamplingReturnsOnlyHits) {
  std::mt19937_64 rng(3);
  std::vector<Code> codes;
  for (int i = 0; i < 5000; ++i) codes.push_back(rng() & LowMask(32));
  const Code query = codes[17];
  FastRandom random(5);
  const auto hits = IterativeSample(codes, query, 12, 20, 100000, random);
  ASSERT_EQ(hits.size(), 20u);
  for (int h : hits) EXPECT_LE(HammingDistance(codes[size_t(h)], query), 12);
  // With radius 0 only the query's own entry (ids are unique random codes).
  const auto exact = IterativeSample(codes, query, 0, 3, 200000, random);
  ASSERT_FALSE(exact.empty());
  for (int h : exact) EXPECT_EQ(codes[size_t(h)], query);
}

TEST(CodeIndex, SaveLoadRoundTripIsExact) {
  std::mt19937_64 rng(9);
  CodeIndexOptions o;
  o.bits = 40;
  o.table_bytes = 4096;
  CodeIndex index(o);
  for (int i = 0; i < 500; ++i) index.Insert(rng() & LowMask(40), i * 3);
  const auto dir = testing::TestDir("index");
  ModelWriter w("code-index");
  index.Write(w, "index");
  w.Save(dir / "m");
  const ModelReader r = ModelReader::Load(dir / "m");
  const CodeIndex loaded = CodeIndex::Read(r, "index");
  EXPECT_EQ(testing::Serialized(loaded, "index"), testing::Serialized(index, "index"));
  const FlipMaskTable masks(40, 2);
  for (int q = 0; q < 20; ++q) {
    const Code query = rng() & LowMask(40);
    EXPECT_EQ(loaded.Lookup(query, 2, masks), index.Lookup(query, 2, masks));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace slowmark::binary
