#include "localize/landmark_geometry.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace slowmark {

void GeometryCheckOptions::Check() const {
  CheckOption(max_size_log_ratio > 0 && max_size_log_ratio <= 10, "GeometryCheckOptions", "max_size_log_ratio",
              "must be in (0, 10]", max_size_log_ratio);
  CheckOption(max_bearing_error > 0 && max_bearing_error <= kPi, "GeometryCheckOptions", "max_bearing_error",
              "must be in (0, pi] rad", max_bearing_error);
  CheckOption(min_distance_m > 0 && min_distance_m <= 100, "GeometryCheckOptions", "min_distance_m",
              "must be in (0, 100] m", min_distance_m);
}

double BearingInRobot(const Box& box, const RecordingInfo& info) {
  const double u = info.camera.WrapU(box.x + 0.5 * box.w);
  const Eigen::Vector3d ray = info.robot_from_camera * info.camera.Unproject({u, box.y + 0.5 * box.h});
  return std::atan2(ray.y(), ray.x());
}

std::optional<LandmarkGeometry> FitLandmarkGeometry(const std::vector<Pose2>& robot_in_world,
                                                    const std::vector<Box>& boxes, const RecordingInfo& info) {
  if (boxes.size() < 20 || boxes.size() != robot_in_world.size()) return std::nullopt;
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Pose2& p = robot_in_world[i];
    const double bearing = p.yaw + BearingInRobot(boxes[i], info);
    const Eigen::Vector2d u(std::cos(bearing), std::sin(bearing));
    const Eigen::Matrix2d across = Eigen::Matrix2d::Identity() - u * u.transpose();  // distance to the ray's line
    a += across;
    b += across * Eigen::Vector2d(p.x, p.y);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a);
  if (!(eig.eigenvalues()(0) > 0.01 * eig.eigenvalues()(1))) return std::nullopt;
  LandmarkGeometry g;
  g.position_in_world = a.ldlt().solve(b);
  std::vector<double> sizes;
  for (size_t i = 0; i < boxes.size(); ++i)
    sizes.push_back(boxes[i].h * (g.position_in_world - Eigen::Vector2d(robot_in_world[i].x, robot_in_world[i].y)).norm());
  std::nth_element(sizes.begin(), sizes.begin() + long(sizes.size() / 2), sizes.end());
  g.size_px_m = sizes[sizes.size() / 2];
  g.views = long(boxes.size());
  if (!(g.size_px_m > 0) || !g.position_in_world.allFinite()) return std::nullopt;
  return g;
}

GeometryResidual CheckGeometry(const Eigen::Vector2d& robot_xy, const std::vector<SeenLandmark>& seen,
                               const RecordingInfo& info, const GeometryCheckOptions& options) {
  GeometryResidual r;
  std::vector<double> observed, expected;  // bearings: in the robot frame, and in the world from robot_xy
  for (const SeenLandmark& s : seen) {
    const Eigen::Vector2d to = s.geometry->position_in_world - robot_xy;
    const double d = std::max(to.norm(), options.min_distance_m);
    r.size_log_ratio = std::max(r.size_log_ratio, std::abs(std::log(s.box.h * d / s.geometry->size_px_m)));
    observed.push_back(BearingInRobot(s.box, info));
    expected.push_back(std::atan2(to.y(), to.x()));
  }
  for (size_t i = 0; i < seen.size(); ++i)
    for (size_t j = i + 1; j < seen.size(); ++j)
      r.bearing_error = std::max(
          r.bearing_error, std::abs(WrapAngle((observed[i] - observed[j]) - (expected[i] - expected[j]))));
  r.consistent = r.size_log_ratio <= options.max_size_log_ratio && r.bearing_error <= options.max_bearing_error;
  return r;
}

}  // namespace slowmark
