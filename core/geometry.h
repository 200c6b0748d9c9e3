// Small geometry types shared by every layer.
//
// World frame: x east, y north, z up, metres. Robot frame: x forward, y left, z up.
// Yaw is the robot's heading, radians, counter-clockwise from the world x axis.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace slowmark {

constexpr double kPi = 3.14159265358979323846;

// A planar robot pose: robot_in_world.
struct Pose2 {
  double x = 0;    // m
  double y = 0;    // m
  double yaw = 0;  // rad
};

// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

// An axis-aligned image box: top-left (x, y) and size (w, h), pixels. On a panorama a box
// that crosses the seam has x + w > image width.
struct Box {
  double x = 0, y = 0, w = 0, h = 0;
  double Area() const { return w * h; }
  double CenterX() const { return x + 0.5 * w; }
  double CenterY() const { return y + 0.5 * h; }
};

// Intersection over union. With panorama_width > 0 boxes are compared on the cylinder:
// x is taken modulo W, widths are capped at W, and a box overlapping another on both sides
// of the seam counts both overlaps.
double IoU(const Box& a, const Box& b, double panorama_width = 0);

// Rotation that takes robot-frame vectors to the camera frame (OpenCV convention) for a
// camera looking along the robot's x axis: robot x -> camera z, y -> -x, z -> -y.
Eigen::Matrix3d CameraFromRobotForward();

}  // namespace slowmark
