// SimulateOptions::Check: documented maxima and finite rates (issue 24 §3, §4), refused before
// anything is rendered or allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::sim {
namespace {

TEST(SimulateOptions, DefaultsPassCheck) { EXPECT_NO_THROW(SimulateOptions().Check()); }

TEST(SimulateOptions, ZoneGridNeedsBothSizes) {
  SimulateOptions o;
  o.zone_grid_cols = 5;
  EXPECT_THROW(o.Check(), UsageError);
  o.zone_grid_rows = 4;
  EXPECT_NO_THROW(o.Check());
  o.zone_grid_rows = 101;
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(ZoneGrid, NamesEqualCellsOverTheLawn) {
  const std::vector<Zone> zones = ZoneGrid({{0, 0}, {10, 0}, {10, 8}, {0, 8}}, 5, 4);
  ASSERT_EQ(zones.size(), 20u);
  EXPECT_EQ(zones.front().name, "c1r1");
  EXPECT_EQ(zones.back().name, "c5r4");
  EXPECT_EQ(zones[1].name, "c2r1");
  EXPECT_DOUBLE_EQ(zones[1].polygon[0].x(), 2.0);
  EXPECT_DOUBLE_EQ(zones.back().polygon[2].y(), 8.0);
}

TEST(SimulateOptions, FramesHaveAMaximum) {
  SimulateOptions o;
  o.frames = 2147483647;
  try {
    o.Check();
    FAIL() << "accepted 2^31 - 1 frames";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("SimulateOptions.frames: must be 0..1000000"), std::string::npos) << e.what();
  }
  o.frames = 1000000;
  EXPECT_NO_THROW(o.Check());
}

TEST(SimulateOptions, FrameRateMustBeFinite) {
  SimulateOptions o;
  for (double bad : {std::numeric_limits<double>::infinity(), std::nan(""), 0.0, -5.0, 1e6}) {
    o.frame_rate = bad;
    EXPECT_THROW(o.Check(), UsageError) << bad;
  }
}

}  // namespace
}  // namespace slowmark::sim
