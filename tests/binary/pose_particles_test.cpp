#include "localize/binary/pose_particles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace slowmark::binary {
namespace {

TEST(PoseParticles, LowVarianceResamplingKeepsProportions) {
  const std::vector<double> w = {0.1, 0.0, 0.6, 0.3};
  std::vector<int> chosen;
  LowVarianceResample(w, 0.37, &chosen);
  ASSERT_EQ(chosen.size(), 4u);
  std::vector<int> count(4, 0);
  for (int c : chosen) ++count[size_t(c)];
  EXPECT_EQ(count[1], 0);
  // Systematic resampling: each count is floor or ceil of N w_i.
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_GE(count[i], int(std::floor(4 * w[i])));
    EXPECT_LE(count[i], int(std::ceil(4 * w[i])));
  }
  std::vector<double> big(1000);
  std::mt19937_64 rng(1);
  for (double& v : big) v = std::uniform_real_distribution<double>(0, 1)(rng);
  LowVarianceResample(big, 0.5, &chosen);
  const double total = std::accumulate(big.begin(), big.end(), 0.0);
  std::vector<int> counts(1000, 0);
  for (int c : chosen) ++counts[size_t(c)];
  for (size_t i = 0; i < 1000; ++i) EXPECT_LE(std::abs(counts[i] - 1000 * big[i] / total), 1.0);
  EXPECT_NEAR(EffectiveSampleSize(std::vector<double>(50, 0.02)), 50, 1e-9);
  EXPECT_NEAR(EffectiveSampleSize({1, 0, 0}), 1, 1e-12);
}

TEST(PoseParticles, ResampleKeepsTheChosenPosesAndEqualizesWeights) {
  PoseParticles p;
  p.Resize(4);
  for (size_t i = 0; i < 4; ++i) p.x[i] = p.y[i] = p.yaw[i] = double(i);
  p.w = {0, 0, 1, 0};
  p.Resample(0.3);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(p.x[i], 2.0);
    EXPECT_EQ(p.yaw[i], 2.0);
    EXPECT_DOUBLE_EQ(p.w[i], 0.25);
  }
  p.w = {1, 1, 2, 0};
  EXPECT_DOUBLE_EQ(p.Normalize(), 4.0);
  EXPECT_DOUBLE_EQ(p.w[2], 0.5);
}

// Two groups: 70 % of the weight near (1, 1) and 30 % near (9, 9). The mode block is the first,
// its mean and covariance those of the first group alone.
TEST(ModeFinder, GivesTheHeavierGroupAndItsCovariance) {
  const std::vector<double> px = {0.9, 1.1, 1.0, 1.0, 9.0, 9.1};
  const std::vector<double> py = {1.0, 1.0, 0.9, 1.1, 9.0, 8.9};
  const std::vector<double> w = {0.175, 0.175, 0.175, 0.175, 0.15, 0.15};
  ModeFinder f;
  const ModeCluster c = f.Find(px.data(), py.data(), w.data(), px.size(), 1.0);
  EXPECT_NEAR(c.x, 1.0, 1e-12);
  EXPECT_NEAR(c.y, 1.0, 1e-12);
  EXPECT_NEAR(c.mass, 0.7, 1e-12);
  EXPECT_NEAR(c.cxx, 0.005, 1e-12);  // two of four at ±0.1
  EXPECT_NEAR(c.cyy, 0.005, 1e-12);
  EXPECT_NEAR(c.cxy, 0.0, 1e-12);
  EXPECT_NEAR(c.spread, 0.1, 1e-12);
  EXPECT_TRUE(f.Contains(1.2, 0.8));
  EXPECT_FALSE(f.Contains(9.0, 9.0));
}

}  // namespace
}  // namespace slowmark::binary
