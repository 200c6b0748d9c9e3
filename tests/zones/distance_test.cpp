#include "localize/zones/distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace slowmark::zones {
namespace {

std::vector<float> RandomHistogram(std::mt19937* rng, int n) {
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> h(static_cast<size_t>(n));
  float sum = 0;
  for (float& v : h) sum += (v = u(*rng) < 0.3f ? 0.f : u(*rng));
  for (float& v : h) v /= sum > 0 ? sum : 1;
  return h;
}

TEST(ChiSquare, ZeroOnEqualHistograms) {
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    const auto h = RandomHistogram(&rng, 16);
    EXPECT_EQ(ChiSquare(h.data(), h.data(), 16), 0.f);
  }
  const std::vector<float> zeros(16, 0.f);
  EXPECT_EQ(ChiSquare(zeros.data(), zeros.data(), 16), 0.f);  // empty bins add nothing (no 0/0)
}

TEST(ChiSquare, Symmetric) {
  std::mt19937 rng(2);
  for (int k = 0; k < 50; ++k) {
    const auto a = RandomHistogram(&rng, 16), b = RandomHistogram(&rng, 16);
    EXPECT_FLOAT_EQ(ChiSquare(a.data(), b.data(), 16), ChiSquare(b.data(), a.data(), 16));
  }
}

TEST(ChiSquare, KnownValues) {
  // (1 - 0)^2 / 1 + (0 - 1)^2 / 1 = 2: disjoint histograms are at the maximum.
  const float a[] = {1, 0}, b[] = {0, 1};
  EXPECT_FLOAT_EQ(ChiSquare(a, b, 2), 2.f);
  // (0.5 - 0.25)^2 / 0.75 + (0.5 - 0.75)^2 / 1.25 = 0.0833333 + 0.05 = 0.1333333
  const float c[] = {0.5f, 0.5f}, d[] = {0.25f, 0.75f};
  EXPECT_NEAR(ChiSquare(c, d, 2), 0.0625 / 0.75 + 0.0625 / 1.25, 1e-6);
  // Odd lengths beyond the 8-lane blocks: 17 bins, one differing in the tail.
  std::vector<float> e(17, 0.1f), f(17, 0.1f);
  f[16] = 0.3f;  // (0.1 - 0.3)^2 / 0.4 = 0.1
  EXPECT_NEAR(ChiSquare(e.data(), f.data(), 17), 0.1, 1e-6);
}

TEST(ChiSquare, SquareRootIsAMetric) {
  // The word index prunes with the triangle inequality on √χ² (distance.h).
  std::mt19937 rng(3);
  for (int k = 0; k < 2000; ++k) {
    const auto a = RandomHistogram(&rng, 16), b = RandomHistogram(&rng, 16), c = RandomHistogram(&rng, 16);
    const float ab = MetricDistance(Metric::kChiSquare, a.data(), b.data(), 16);
    const float bc = MetricDistance(Metric::kChiSquare, b.data(), c.data(), 16);
    const float ac = MetricDistance(Metric::kChiSquare, a.data(), c.data(), 16);
    EXPECT_LE(ac, ab + bc + 1e-5f);
  }
}

TEST(SquaredL2, KnownValue) {
  const float a[] = {1, 2, 3}, b[] = {4, 6, 3};
  EXPECT_FLOAT_EQ(SquaredL2(a, b, 3), 25.f);
  EXPECT_FLOAT_EQ(MetricDistance(Metric::kL2, a, b, 3), 5.f);
  EXPECT_DOUBLE_EQ(MetricRadius(Metric::kL2, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(MetricRadius(Metric::kChiSquare, 0.25), 0.5);
}

TEST(BoundedSquaredDistance, ExactBelowTheBoundAndAboveItOtherwise) {
  std::mt19937 rng(4);
  std::normal_distribution<float> g;
  for (int k = 0; k < 200; ++k) {
    std::vector<float> a(128), b(128);
    for (auto& v : a) v = g(rng);
    for (auto& v : b) v = g(rng);
    const float exact = SquaredL2(a.data(), b.data(), 128);
    EXPECT_EQ(BoundedSquaredDistance(Metric::kL2, a.data(), b.data(), 128, exact + 1), exact);
    EXPECT_GT(BoundedSquaredDistance(Metric::kL2, a.data(), b.data(), 128, exact / 2), exact / 2);
  }
}

}  // namespace
}  // namespace slowmark::zones
