#include "poses/ground_plane.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/error.h"

namespace slowmark {
namespace {

TEST(GroundPlane, UpComesFromTheOrientationsNotTheCentres) {
  // Robots on a plane tilted by a known rotation, with headings spread and small wobble.
  const Eigen::Matrix3d model_from_world =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  std::vector<Eigen::Matrix3d> rotations;
  for (int i = 0; i < 20; ++i) {
    const double wobble = (i % 2 ? 1 : -1) * 0.02;
    rotations.push_back(model_from_world *
                        Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                        Eigen::AngleAxisd(wobble, Eigen::Vector3d::UnitX()).toRotationMatrix());
  }
  const GroundPlane plane = FitGroundPlane(rotations);
  EXPECT_LT((plane.up_in_model - model_from_world.col(2)).norm(), 1e-3);
  EXPECT_NEAR(plane.median_tilt, 0.02, 1e-3);
  EXPECT_LT((plane.level_from_model * plane.up_in_model - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // Headings differ by the generating yaw steps.
  const double yaw0 = LevelYaw(plane, rotations[0]);
  const double yaw1 = LevelYaw(plane, rotations[1]);
  EXPECT_NEAR(WrapAngle(yaw1 - yaw0), 0.3, 1e-3);
}

TEST(GroundPlane, FailsWithoutAConsistentUp) {
  EXPECT_THROW(FitGroundPlane({}), Error);
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THROW(FitGroundPlane({Eigen::Matrix3d::Identity(), flip}), Error);
}

}  // namespace
}  // namespace slowmark
