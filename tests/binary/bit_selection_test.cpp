#include "localize/binary/bit_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "binary_test_util.h"

namespace slowmark::binary {
namespace {

// A corridor whose codes have 8 informative bits (stable per place) and 8 noise bits (random
// at every observation): planned removal must remove noise bits first.
struct Corridor {
  BinaryMap map;
  RunSequence run;
};

Corridor MakeCorridor(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 150; ++i) {
    codes.push_back(rng() & LowMask(16));
    pos.emplace_back(0.2 * i, 0);
  }
  BinaryMapOptions mo;
  mo.bits = 16;
  Corridor c{BinaryMap::FromLocations(codes, pos, mo), {}};
  for (int i = 0; i < 150; ++i) {
    Code observed = testing::FlipBits(codes[size_t(i)], 8, 0.05, rng);  // bits 0..7: informative
    observed = (observed & 0xff) | ((rng() & 0xff) << 8);               // bits 8..15: noise
    c.run.codes.push_back(observed);
    c.run.truth.push_back(pos[size_t(i)]);
    c.run.odometry.push_back(Pose2{0.2 * i, 0, 0});
  }
  return c;
}

TEST(BitSelection, DefaultsPassCheck) { EXPECT_NO_THROW(LocalizationTaskOptions{}.Check()); }

TEST(BitSelection, RelativePoseIsInThePreviousFrame) {
  const Pose2 d = RelativePose({1, 1, kPi / 2}, {1, 2, kPi});
  EXPECT_NEAR(d.x, 1, 1e-12);
  EXPECT_NEAR(d.y, 0, 1e-12);
  EXPECT_NEAR(d.yaw, kPi / 2, 1e-12);
}

TEST(BitSelection, TasksSucceedOnAnEasyCorridor) {
  const Corridor c = MakeCorridor(1);
  LocalizationTaskOptions o;
  o.tasks = 20;
  o.viewpoints = 80;  // 8 useful bits of 16 at c_L = 2: about 1.2x evidence per viewpoint
  o.filter.particles = 2000;
  o.success_radius = 0.5;
  const TaskReport r = RunLocalizationTasks(c.map, c.run, o);
  EXPECT_GE(r.success_ratio, 0.8);
  EXPECT_EQ(r.final_errors.size(), 20u);
  EXPECT_LT(r.mean_error_curve.back(), r.mean_error_curve.front());
  // Same options, same result (deterministic for a seed, whatever the threads).
  EXPECT_EQ(RunLocalizationTasks(c.map, c.run, o).final_errors, r.final_errors);
}

TEST(BitSelection, PlannedRemovalDropsNoiseBitsFirst) {
  const Corridor c = MakeCorridor(2);
  LocalizationTaskOptions o;
  o.tasks = 12;
  o.viewpoints = 30;
  o.filter.particles = 1000;
  o.success_radius = 0.5;
  std::vector<double> scores;
  const std::vector<int> order = PlannedRemovalOrder(c.map, c.run, o, 6, &scores);
  ASSERT_EQ(order.size(), 6u);
  EXPECT_EQ(std::set<int>(order.begin(), order.end()).size(), 6u);
  int noise = 0;
  for (int b : order) noise += b >= 8;
  EXPECT_GE(noise, 5);
  EXPECT_EQ(scores.size(), 6u);
  const Code mask = MaskAfterRemoval(16, order, 6);
  EXPECT_EQ(__builtin_popcountll(mask), 10);
  const auto random = RandomRemovalOrder(16, 3);
  EXPECT_EQ(std::set<int>(random.begin(), random.end()).size(), 16u);
}

}  // namespace
}  // namespace slowmark::binary
