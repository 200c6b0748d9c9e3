#include "core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace slowmark {
namespace {

TEST(IoU, PlainBoxes) {
  const Box a{10, 10, 20, 10};
  EXPECT_DOUBLE_EQ(IoU(a, a), 1.0);
  EXPECT_DOUBLE_EQ(IoU(a, Box{100, 10, 20, 10}), 0.0);
  EXPECT_DOUBLE_EQ(IoU(a, Box{20, 10, 20, 10}), 100.0 / 300.0);  // half overlap: 1/3
  EXPECT_DOUBLE_EQ(IoU(a, Box{10, 15, 20, 10}), 100.0 / 300.0);
  EXPECT_DOUBLE_EQ(IoU(Box{0, 0, 0, 0}, Box{0, 0, 0, 0}), 0.0);
  EXPECT_DOUBLE_EQ(IoU(a, Box{1430, 10, 20, 10}), 0.0);  // no wrap without a width
}

TEST(IoU, PanoramaSeamWrap) {
  const double W = 1440;
  const Box across{1430, 0, 20, 10};  // covers 1430..1440 and 0..10
  EXPECT_DOUBLE_EQ(IoU(across, Box{0, 0, 10, 10}, W), 100.0 / 200.0);
  EXPECT_DOUBLE_EQ(IoU(Box{0, 0, 10, 10}, across, W), 100.0 / 200.0);
  EXPECT_DOUBLE_EQ(IoU(across, Box{-10, 0, 20, 10}, W), 1.0);  // same box, other convention
  EXPECT_DOUBLE_EQ(IoU(across, Box{1430 + W, 0, 20, 10}, W), 1.0);
  EXPECT_DOUBLE_EQ(IoU(across, Box{700, 0, 20, 10}, W), 0.0);
}

TEST(IoU, WideBoxesOverlapOnBothSides) {
  const double W = 100;
  const Box a{0, 0, 60, 1};   // 0..60
  const Box b{50, 0, 60, 1};  // 50..100 and 0..10
  EXPECT_DOUBLE_EQ(IoU(a, b, W), 20.0 / 100.0);  // overlaps 50..60 and 0..10
  EXPECT_DOUBLE_EQ(IoU(Box{0, 0, 150, 1}, Box{0, 0, 100, 1}, W), 1.0);  // capped at W
}

TEST(WrapAngle, IntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(WrapAngle(0), 0);
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3 * kPi + 0.5), -kPi + 0.5, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.25), -0.25, 1e-15);
}

// Issue 24: wraps are one step (std::fmod / std::remainder), whatever the distance.
TEST(WrapIndex, IntoZeroToN) {
  EXPECT_EQ(WrapIndex(0, 360), 0);
  EXPECT_EQ(WrapIndex(359, 360), 359);
  EXPECT_EQ(WrapIndex(360, 360), 0);
  EXPECT_EQ(WrapIndex(-1, 360), 359);
  EXPECT_EQ(WrapIndex(-721, 360), 359);
  EXPECT_EQ(WrapIndex(725, 360), 5);
}

TEST(WrapX, HugeValuesInOneStep) {
  EXPECT_DOUBLE_EQ(WrapX(-1, 360), 359);
  EXPECT_DOUBLE_EQ(WrapX(725, 360), 5);
  const double w = WrapX(1e308, 1440);
  EXPECT_GE(w, 0);
  EXPECT_LT(w, 1440);
  EXPECT_TRUE(std::isnan(WrapX(std::numeric_limits<double>::infinity(), 1440)));
}

TEST(UnwrapNear, ClosestCopyInOneStep) {
  EXPECT_EQ(UnwrapNear(10, 5, 360), 10);           // already near: unchanged
  EXPECT_DOUBLE_EQ(UnwrapNear(350, 5, 360), -10);  // across the seam
  EXPECT_DOUBLE_EQ(UnwrapNear(5 + 3 * 360 + 1, 5, 360), 6);
  EXPECT_DOUBLE_EQ(UnwrapNear(-7 * 360 + 2, 0, 360), 2);
  EXPECT_DOUBLE_EQ(UnwrapNear(185, 5, 360), 185);   // a tie stays where it is (as the old loops)
  EXPECT_DOUBLE_EQ(UnwrapNear(-175, 5, 360), -175);
  EXPECT_DOUBLE_EQ(UnwrapNear(545, 5, 360), 185);   // 1.5 widths: down to the tie, not past it
  for (double x : {1e308, -1e308, 1e20, -3.7e15}) {
    const double u = UnwrapNear(x, 100, 1440);
    EXPECT_LE(std::abs(u - 100), 720) << x;
  }
  EXPECT_TRUE(std::isnan(UnwrapNear(std::numeric_limits<double>::infinity(), 0, 360)));
}

TEST(CameraFromRobotForward, MapsAxes) {
  const Eigen::Matrix3d r = CameraFromRobotForward();
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
}

}  // namespace
}  // namespace slowmark
