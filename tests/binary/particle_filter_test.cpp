#include "localize/binary/particle_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "binary_test_util.h"

namespace slowmark::binary {
namespace {

TEST(ParticleFilter, DefaultsPassCheck) {
  EXPECT_NO_THROW(ParticleFilterOptions{}.Check());
  ParticleFilterOptions o;
  o.c_l = 1.0;
  EXPECT_THROW(o.Check(), UsageError);
}

// A synthetic 1D corridor: 300 location IDs 0.5 m apart with random 32-bit codes; the robot
// drives along it with noisy odometry and observes its place's code with 20 % of the bits
// flipped. From a uniform start the filter must converge onto the true location.
TEST(ParticleFilter, ConvergesOnSynthetic1dCorridor) {
  std::mt19937_64 rng(11);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 300; ++i) {
    codes.push_back(rng() & LowMask(32));
    pos.emplace_back(0.5 * i, 0);
  }
  BinaryMapOptions mo;
  const BinaryMap map = BinaryMap::FromLocations(codes, pos, mo);
  int converged = 0;
  for (int run = 0; run < 5; ++run) {
    ParticleFilterOptions o;
    o.particles = 5000;
    o.random_seed = 100 + run;
    ParticleFilter filter(map, o);
    const PositionEstimate start = filter.Estimate();
    EXPECT_LT(start.mass, 0.2);  // uniform: no mode yet
    double truth = 20 + 30 * run;
    std::normal_distribution<double> odo_noise(0, 0.02);
    for (int v = 0; v < 100; ++v) {
      if (v > 0) {
        truth += 1.0;  // one ID (0.5 m) per viewpoint
        MotionInput m;
        m.odometry_delta = Pose2{0.5 + odo_noise(rng), 0, 0};
        filter.Motion(m);
      }
      const Code observed = testing::FlipBits(codes[size_t(std::lround(truth))], 32, 0.2, rng);
      filter.Perception(observed);
      filter.SensorReset(observed);
    }
    const PositionEstimate e = filter.Estimate();
    if (std::abs(e.location_id - truth) < 2.0 && std::abs(e.x - 0.5 * truth) < 1.0) ++converged;
    EXPECT_GT(e.mass, 0.5);
    EXPECT_LT(e.spread, 1.0);
    EXPECT_GT(filter.resample_count(), 0);
  }
  EXPECT_EQ(converged, 5);
}

// Same with motion bits only (no odometry): the robot moves one ID per viewpoint when moving.
TEST(ParticleFilter, ConvergesWithMotionBitsOnly) {
  std::mt19937_64 rng(12);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 200; ++i) {
    codes.push_back(rng() & LowMask(32));
    pos.emplace_back(0.07 * i, 0);
  }
  const BinaryMap map = BinaryMap::FromLocations(codes, pos, BinaryMapOptions{});
  ParticleFilterOptions o;
  o.particles = 5000;
  o.motion_bit_step = 0.07;
  o.motion_bit_step_noise = 0.3;
  ParticleFilter filter(map, o);
  double truth = 30;
  for (int v = 0; v < 100; ++v) {
    const bool moving = v % 10 < 7;  // stops now and then
    if (v > 0) {
      if (moving) truth += 1;
      MotionInput m;
      m.moving = moving;
      filter.Motion(m);
    }
    const Code observed = testing::FlipBits(codes[size_t(truth)], 32, 0.15, rng);
    filter.Perception(observed);
    filter.SensorReset(observed);
  }
  EXPECT_NEAR(filter.Estimate().location_id, truth, 2.0);
}

// 2D cells with odometry: a robot drives a loop in a 10 × 10 m field of random cell codes.
TEST(ParticleFilter, ConvergesOn2dCells) {
  std::mt19937_64 rng(13);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (double x = 0.25; x < 10; x += 0.5)
    for (double y = 0.25; y < 10; y += 0.5) {
      pos.emplace_back(x, y);
      codes.push_back(rng() & LowMask(32));
    }
  BinaryMapOptions mo;
  mo.cell_margin = 0.2;
  const BinaryMap map = BinaryMap::FromCells(codes, pos, mo);
  auto cell_code = [&](double x, double y) { return map.code(size_t(map.CellAt(x, y))); };
  ParticleFilterOptions o;
  o.particles = 10000;
  ParticleFilter filter(map, o);
  Pose2 robot{5, 2, 0.0};  // circle of radius 3 m around (5, 5)
  for (int v = 0; v < 120; ++v) {
    if (v > 0) {
      const Pose2 delta{0.15, 0, 0.05};  // a wide circle
      const double c = std::cos(robot.yaw), s = std::sin(robot.yaw);
      robot = {robot.x + c * delta.x, robot.y + s * delta.x, robot.yaw + delta.yaw};
      MotionInput m;
      m.odometry_delta = delta;
      filter.Motion(m);
    }
    const Code observed = testing::FlipBits(cell_code(robot.x, robot.y), 32, 0.15, rng);
    filter.Perception(observed);
    filter.SensorReset(observed);
  }
  const PositionEstimate e = filter.Estimate();
  EXPECT_LT(std::hypot(e.x - robot.x, e.y - robot.y), 0.75);
}

}  // namespace
}  // namespace slowmark::binary
