#include "core/geometry.h"

#include <gtest/gtest.h>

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

TEST(CameraFromRobotForward, MapsAxes) {
  const Eigen::Matrix3d r = CameraFromRobotForward();
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
}

}  // namespace
}  // namespace slowmark
