#include "localize/landmark_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace slowmark {
namespace {

RecordingInfo PanoramaInfo() {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(1440, 240, 1.0471975511965976);
  return info;
}

// The box a landmark at `landmark` (m, world) of `size` (px m) makes from `pose`: its centre
// column through the camera model, its height size / distance.
Box BoxSeenFrom(const Pose2& pose, const Eigen::Vector2d& landmark, double size, const RecordingInfo& info) {
  const Eigen::Vector2d to = landmark - Eigen::Vector2d(pose.x, pose.y);
  const double bearing = std::atan2(to.y(), to.x()) - pose.yaw;
  const Eigen::Vector3d in_robot(std::cos(bearing), std::sin(bearing), 0);
  Eigen::Vector2d px;
  EXPECT_TRUE(info.camera.Project(info.robot_from_camera.transpose() * in_robot, &px));
  const double h = size / to.norm();
  return {px.x() - 0.25 * h, px.y() - 0.5 * h, 0.5 * h, h};
}

TEST(LandmarkGeometry, BearingFollowsTheCameraAndTheMounting) {
  const RecordingInfo info = PanoramaInfo();
  for (double b : {-2.5, -1.0, 0.0, 0.7, 3.0}) {
    const Box box = BoxSeenFrom({0, 0, 0}, {5 * std::cos(b), 5 * std::sin(b)}, 400, info);
    EXPECT_NEAR(BearingInRobot(box, info), b, 1e-6) << b;
  }
}

TEST(LandmarkGeometry, FitFindsTheLandmarkFromNoisyViews) {
  const RecordingInfo info = PanoramaInfo();
  const Eigen::Vector2d landmark(7.5, 18.2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(2, 14), y(2, 12), yaw(-3, 3);
  std::normal_distribution<double> noise(0, 2.0);  // px
  std::vector<Pose2> poses;
  std::vector<Box> boxes;
  for (int i = 0; i < 200; ++i) {
    poses.push_back({x(rng), y(rng), yaw(rng)});
    Box b = BoxSeenFrom(poses.back(), landmark, 500, info);
    b.x += noise(rng);
    b.h *= 1 + 0.02 * noise(rng);
    boxes.push_back(b);
  }
  const auto g = FitLandmarkGeometry(poses, boxes, info);
  ASSERT_TRUE(g);
  EXPECT_LT((g->position_in_world - landmark).norm(), 0.3);
  EXPECT_NEAR(g->size_px_m, 500, 15);
  EXPECT_EQ(g->views, 200);
  // Too few views, or all rays along one line, fix no place.
  EXPECT_FALSE(FitLandmarkGeometry({poses.begin(), poses.begin() + 10}, {boxes.begin(), boxes.begin() + 10}, info));
  std::vector<Pose2> line;
  std::vector<Box> line_boxes;
  for (int i = 0; i < 50; ++i) {
    line.push_back({7.5, 2.0 + 0.1 * i, 0.3});
    line_boxes.push_back(BoxSeenFrom(line.back(), landmark, 500, info));
  }
  EXPECT_FALSE(FitLandmarkGeometry(line, line_boxes, info));
}

TEST(LandmarkGeometry, CheckPassesTheTruePositionAndFlagsAFarOne) {
  const RecordingInfo info = PanoramaInfo();
  const LandmarkGeometry door{{7.5, 18.2}, 500, 100}, gate{{-0.2, 8.7}, 300, 100};
  const Pose2 robot{9.0, 6.0, 1.1};
  const std::vector<SeenLandmark> seen = {{&door, BoxSeenFrom(robot, door.position_in_world, 500, info)},
                                          {&gate, BoxSeenFrom(robot, gate.position_in_world, 300, info)}};
  const GeometryCheckOptions o;
  const GeometryResidual here = CheckGeometry({9.0, 6.0}, seen, info, o);
  EXPECT_TRUE(here.consistent);
  EXPECT_LT(here.size_log_ratio, 1e-6);
  EXPECT_LT(here.bearing_error, 1e-6);
  EXPECT_TRUE(CheckGeometry({9.2, 6.1}, seen, info, o).consistent);  // 0.22 m off: within the bounds
  // 4 m nearer the door: its box is too small for that distance.
  const GeometryResidual nearer = CheckGeometry({9.0, 10.0}, seen, info, o);
  EXPECT_FALSE(nearer.consistent);
  EXPECT_GT(nearer.size_log_ratio, o.max_size_log_ratio);
  // At the same distance from the door, south-east of it: the door's size fits, the angle
  // between door and gate does not (0.33 rad off).
  const double d = (door.position_in_world - Eigen::Vector2d(9.0, 6.0)).norm();
  const Eigen::Vector2d mirrored = door.position_in_world + d * Eigen::Vector2d(std::cos(-kPi / 4), std::sin(-kPi / 4));
  const GeometryResidual other = CheckGeometry(mirrored, {seen[0]}, info, o);
  EXPECT_TRUE(other.consistent);  // one landmark alone cannot tell
  const GeometryResidual both = CheckGeometry(mirrored, seen, info, o);
  EXPECT_GT(both.bearing_error, o.max_bearing_error);
  EXPECT_FALSE(both.consistent);
}

TEST(LandmarkGeometry, OptionsAreChecked) {
  GeometryCheckOptions o;
  o.Check();
  o.max_bearing_error = 0;
  EXPECT_THROW(o.Check(), Error);
  o = GeometryCheckOptions();
  o.max_size_log_ratio = -1;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace slowmark
