#include "landmarks/box_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

namespace slowmark::detector {
namespace {

TEST(BoxRefinement, ParabolaPeakFindsTheVertex) {
  // Samples of -(x - 0.3)² at -1, 0, 1.
  auto f = [](double x) { return -(x - 0.3) * (x - 0.3); };
  EXPECT_NEAR(ParabolaPeak(f(-1), f(0), f(1)), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(ParabolaPeak(1, 2, 1), 0.0);    // symmetric
  EXPECT_DOUBLE_EQ(ParabolaPeak(3, 1, 2), 0.0);    // convex: no peak
  EXPECT_DOUBLE_EQ(ParabolaPeak(0, 0, 0), 0.0);    // flat
  EXPECT_DOUBLE_EQ(ParabolaPeak(0, 3, 4), 0.5);    // vertex at 1, beyond a neighbour: clamped
  EXPECT_DOUBLE_EQ(ParabolaPeak(4, 3, 0), -0.5);
}

TEST(BoxRefinement, StretchesSpanAStepEachSideWithinTheTrainedOnes) {
  const DetectorOptions o;  // stretch {1, 1.8, 3.2, 5.6}
  const std::vector<double> at1 = RefineStretches(1.0, 2, o);
  ASSERT_EQ(at1.size(), 3u);  // the lower side is clamped to 1
  EXPECT_DOUBLE_EQ(at1[0], 1.0);
  EXPECT_NEAR(at1[1], std::sqrt(1.8), 1e-12);
  EXPECT_NEAR(at1[2], 1.8, 1e-12);
  const std::vector<double> at32 = RefineStretches(3.2, 2, o);
  ASSERT_EQ(at32.size(), 5u);
  EXPECT_NEAR(at32[0], 3.2 / 1.8, 1e-12);
  EXPECT_NEAR(at32[2], 3.2, 1e-12);
  EXPECT_DOUBLE_EQ(at32[4], 5.6);  // 3.2 · 1.8 = 5.76, clamped to the largest stretch
  for (size_t i = 1; i < at32.size(); ++i) EXPECT_GT(at32[i], at32[i - 1]);
}

TEST(BoxRefinement, KeepsTheBoxWhenOffOrNothingFound) {
  DetectorOptions o;
  LandmarkModel m;
  m.cells_w = m.cells_h = 5;
  const cv::Mat image(120, 360, CV_8UC3, cv::Scalar(90, 120, 150));
  Best best;
  best.box = {100.5, 40.25, 30, 20};
  best.found = false;
  const Box same = RefineBox(m, image, best, o, 0);
  EXPECT_EQ(same.x, best.box.x);
  EXPECT_EQ(same.h, best.box.h);
  best.found = true;
  o.refinement.steps = 0;
  const Box off = RefineBox(m, image, best, o, 0);
  EXPECT_EQ(off.x, best.box.x);
  EXPECT_EQ(off.y, best.box.y);
  EXPECT_EQ(off.w, best.box.w);
}

}  // namespace
}  // namespace slowmark::detector
