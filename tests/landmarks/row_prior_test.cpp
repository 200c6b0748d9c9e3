#include "landmarks/row_prior.h"

#include <gtest/gtest.h>

#include <vector>

namespace slowmark::detector {
namespace {

// Boxes of heights h whose centre row is a + b·h, at x = 10.
std::vector<Box> OnLine(double a, double b, const std::vector<double>& heights) {
  std::vector<Box> boxes;
  for (double h : heights) boxes.push_back({10, a + b * h - 0.5 * h, 0.8 * h, h});
  return boxes;
}

TEST(RowPrior, FitsExactBoxesWithTheLeastTolerance) {
  const RowPrior p = FitRowPrior(OnLine(100, -0.4, {10, 20, 30, 45, 60}), 6);
  EXPECT_NEAR(p.a, 100, 1e-9);
  EXPECT_NEAR(p.b, -0.4, 1e-9);
  EXPECT_DOUBLE_EQ(p.tolerance, 6);
}

TEST(RowPrior, IgnoresAnOutlier) {
  std::vector<Box> boxes = OnLine(80, 0.25, {8, 12, 16, 20, 24, 28, 32, 36});
  boxes.push_back({10, 5, 20, 25});  // centre row 17.5 instead of 86.25
  const RowPrior p = FitRowPrior(boxes, 3);
  EXPECT_NEAR(p.a, 80, 1e-6);
  EXPECT_NEAR(p.b, 0.25, 1e-6);
  EXPECT_DOUBLE_EQ(p.tolerance, 3);
}

TEST(RowPrior, SameHeightsGiveAFlatPrior) {
  const RowPrior p = FitRowPrior({{0, 40, 10, 20}, {5, 42, 10, 20}, {9, 44, 10, 20}}, 2);
  EXPECT_DOUBLE_EQ(p.b, 0);
  EXPECT_NEAR(p.a, 52, 1e-9);  // the mean centre row
  EXPECT_GE(p.tolerance, 2);
}

TEST(RowPrior, ReachesBelowCameraWhenTheLowerEdgeDescends) {
  EXPECT_TRUE(LabelReachesBelowCamera(0.0, 1));    // centred on the horizon
  EXPECT_TRUE(LabelReachesBelowCamera(-0.4, 1));   // lower edge at +0.1 h
  EXPECT_FALSE(LabelReachesBelowCamera(-0.6, 1));  // wholly above the camera
  EXPECT_FALSE(LabelReachesBelowCamera(-0.45, 1.25));  // with context: 0.5 / 1.25 = 0.4
}

}  // namespace
}  // namespace slowmark::detector
