#include "poses/odometry_alignment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace slowmark {

void OdometryAlignmentOptions::Check() const {
  if (!(anchor_distance >= 0)) throw UsageError("--odometry-anchor must be >= 0 m");
}

namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Odometry path length over reconstruction path length, robust to jumps in either.
double PathScale(const std::vector<Eigen::Vector2d>& level_xy, const std::vector<Pose2>& odometry) {
  std::vector<double> ratios, odo_steps, level_steps;
  for (size_t i = 1; i < level_xy.size(); ++i) {
    const double l = (level_xy[i] - level_xy[i - 1]).norm();
    const double o = std::hypot(odometry[i].x - odometry[i - 1].x, odometry[i].y - odometry[i - 1].y);
    if (l < 1e-12 || o < 1e-6) continue;  // standing still
    ratios.push_back(o / l);
    odo_steps.push_back(o);
    level_steps.push_back(l);
  }
  if (ratios.empty()) throw Error("--align odometry: the robot never moved, no scale to take");
  const double median = Median(ratios);
  double o_sum = 0, l_sum = 0;
  for (size_t k = 0; k < ratios.size(); ++k)
    if (ratios[k] <= 1.5 * median && ratios[k] >= median / 1.5) {
      o_sum += odo_steps[k];
      l_sum += level_steps[k];
    }
  return o_sum / l_sum;
}

}  // namespace

Similarity2 AlignToOdometry(const std::vector<Eigen::Vector2d>& level_xy,
                            const std::vector<double>& level_yaw,
                            const std::vector<Pose2>& odometry,
                            const OdometryAlignmentOptions& options) {
  options.Check();
  if (level_xy.size() < 2 || level_yaw.size() != level_xy.size() ||
      odometry.size() != level_xy.size())
    throw Error("--align odometry: needs at least 2 registered frames with odometry");
  Similarity2 t;
  t.scale = PathScale(level_xy, odometry);
  // The anchor: the frames of the first anchor_distance metres driven.
  size_t anchor_end = 1;
  double driven = 0;
  while (anchor_end < odometry.size()) {
    driven += std::hypot(odometry[anchor_end].x - odometry[anchor_end - 1].x,
                         odometry[anchor_end].y - odometry[anchor_end - 1].y);
    if (driven > options.anchor_distance) break;
    ++anchor_end;
  }
  double s = 0, c = 0;
  for (size_t i = 0; i < anchor_end; ++i) {
    const double d = WrapAngle(odometry[i].yaw - level_yaw[i]);
    s += std::sin(d);
    c += std::cos(d);
  }
  t.rotation = Eigen::Rotation2Dd(std::atan2(s, c)).toRotationMatrix();
  std::vector<double> dx, dy;
  for (size_t i = 0; i < anchor_end; ++i) {
    const Eigen::Vector2d p = t.scale * (t.rotation * level_xy[i]);
    dx.push_back(odometry[i].x - p.x());
    dy.push_back(odometry[i].y - p.y());
  }
  t.translation = Eigen::Vector2d(Median(dx), Median(dy));
  return t;
}

}  // namespace slowmark
