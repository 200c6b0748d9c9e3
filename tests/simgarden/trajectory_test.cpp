#include "tools/simgarden/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"

namespace slowmark::sim {
namespace {

Scene Sim18() {
  SceneOptions o;
  o.name = "sim18";
  return BuildScene(o);
}

TEST(Trajectory, DefaultOptionsPassCheck) {
  EXPECT_NO_THROW(TrajectoryOptions().Check());
  EXPECT_NO_THROW(OdometryOptions().Check());
}

TEST(Trajectory, GridOnSim18HasAbout1250PositionsAtHalfMetreSpacing) {
  TrajectoryOptions o;
  o.kind = "grid";
  o.random_seed = 7;
  const std::vector<Pose2> grid = MakeTrajectory(Sim18(), o);
  EXPECT_GE(grid.size(), 1150u);
  EXPECT_LE(grid.size(), 1350u);
  // Neighbours along a row are 0.5 m apart; headings vary.
  EXPECT_NEAR(std::hypot(grid[1].x - grid[0].x, grid[1].y - grid[0].y), 0.5, 1e-9);
  EXPECT_GT(std::abs(WrapAngle(grid[1].yaw - grid[0].yaw)), 1e-3);
}

TEST(Trajectory, FramesLimitsTheGrid) {
  TrajectoryOptions o;
  o.kind = "grid";
  o.frames = 100;
  EXPECT_EQ(MakeTrajectory(Sim18(), o).size(), 100u);
}

TEST(Trajectory, EveryKindStaysInFreeSpaceAtMowerSpeed) {
  const Scene scene = Sim18();
  for (const std::string& kind : TrajectoryNames()) {
    if (kind == "grid") continue;
    TrajectoryOptions o;
    o.kind = kind;
    o.frames = 1200;
    const std::vector<Pose2> poses = MakeTrajectory(scene, o);
    ASSERT_EQ(poses.size(), 1200u) << kind;
    const double step = o.speed / o.frame_rate;
    int outside = 0;
    for (size_t k = 0; k < poses.size(); ++k) {
      if (!scene.IsFree({poses[k].x, poses[k].y}, 0.5 * o.robot_radius)) ++outside;
      if (k > 0) {
        EXPECT_LE(std::hypot(poses[k].x - poses[k - 1].x, poses[k].y - poses[k - 1].y), step * 1.01) << kind;
      }
    }
    EXPECT_EQ(outside, 0) << kind;
  }
}

TEST(Trajectory, RandomTraversalCoversTheGarden) {
  TrajectoryOptions o;
  o.kind = "random";
  o.frames = 6000;
  const std::vector<Pose2> poses = MakeTrajectory(Sim18(), o);
  // Visit at least 60 % of the 2 m cells of the 18 x 18 m lawn.
  std::vector<int> seen(81, 0);
  for (const Pose2& p : poses) seen[std::min(8, int(p.y / 2)) * 9 + std::min(8, int(p.x / 2))] = 1;
  int cells = 0;
  for (int s : seen) cells += s;
  EXPECT_GE(cells, 49);
}

TEST(Trajectory, SameSeedSameTrajectoryOtherSeedDiffers) {
  TrajectoryOptions o;
  o.frames = 200;
  const auto a = MakeTrajectory(Sim18(), o), b = MakeTrajectory(Sim18(), o);
  o.random_seed = 2;
  const auto c = MakeTrajectory(Sim18(), o);
  EXPECT_EQ(a.back().x, b.back().x);
  EXPECT_NE(a.back().x, c.back().x);
}

TEST(Odometry, DriftsRealisticallyFromTheTruth) {
  TrajectoryOptions o;
  o.kind = "border";
  o.frames = 1500;
  const std::vector<Pose2> truth = MakeTrajectory(Sim18(), o);
  const std::vector<Pose2> odom = MakeOdometry(truth, OdometryOptions());
  ASSERT_EQ(odom.size(), truth.size());
  EXPECT_EQ(odom[0].x, truth[0].x);
  double path = 0;
  for (size_t k = 1; k < truth.size(); ++k) path += std::hypot(truth[k].x - truth[k - 1].x, truth[k].y - truth[k - 1].y);
  const double end_error = std::hypot(odom.back().x - truth.back().x, odom.back().y - truth.back().y);
  // Wheel odometry on grass: clearly off after 100 m, but not wildly (0.5 % .. 25 % of the path).
  EXPECT_GT(end_error, 0.005 * path);
  EXPECT_LT(end_error, 0.25 * path);
}

// Issue 24 §3: --frames 2147483647 allocated every pose before the first frame (5.6 GB); the
// count has a documented maximum, and rates are finite.
TEST(Trajectory, CountsAndRatesHaveDocumentedRanges) {
  TrajectoryOptions o;
  o.frames = 2147483647;
  EXPECT_THROW(o.Check(), UsageError);
  o.frames = 1000000;
  EXPECT_NO_THROW(o.Check());
  o.frame_rate = std::numeric_limits<double>::infinity();
  EXPECT_THROW(o.Check(), UsageError);
}

}  // namespace
}  // namespace slowmark::sim
