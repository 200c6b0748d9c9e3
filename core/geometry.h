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

// Wraps x into [0, width) in one step (std::fmod), whatever its size; width > 0. A panorama's
// columns repeat every `width` pixels. Non-finite x gives NaN (never a loop).
inline double WrapX(double x, double width) {
  x = std::fmod(x, width);
  if (x < 0) x += width;
  if (x >= width) x -= width;  // -1e-17 + width rounds to width
  return x;
}

// Wraps an integer index (a panorama column) into [0, n); n > 0. The integer twin of WrapX.
inline int WrapIndex(int i, int n) { return ((i % n) + n) % n; }

// The copy of x on the cylinder of circumference `width` that lies closest to `ref`:
// x + k·width with x − ref in [−width/2, width/2] (one step, any k; width > 0). When x is
// already within half a width of ref it is returned unchanged.
inline double UnwrapNear(double x, double ref, double width) {
  const double d = x - ref;
  if (!(d > 0.5 * width || d < -0.5 * width)) return x;  // in range, or NaN
  // Whole widths to remove, rounded so that a tie stays on the side it came from.
  const double k = d > 0 ? std::ceil(d / width - 0.5) : std::floor(d / width + 0.5);
  x -= k * width;
  if (x - ref > 0.5 * width || x - ref < -0.5 * width) x = ref + std::remainder(x - ref, width);
  return x;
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
