#include "poses/ground_plane.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace slowmark {

GroundPlane FitGroundPlane(const std::vector<Eigen::Matrix3d>& world_from_robot_in_model) {
  if (world_from_robot_in_model.empty())
    throw Error("ground plane: no registered camera to take the up direction from");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Matrix3d& r : world_from_robot_in_model) sum += r.col(2);
  if (sum.norm() < 1e-6 * world_from_robot_in_model.size())
    throw Error("ground plane: the cameras' up directions cancel out; check the mounting "
                "(recording.json camera_in_robot)");
  GroundPlane plane;
  plane.up_in_model = sum.normalized();
  plane.level_from_model =
      Eigen::Quaterniond::FromTwoVectors(plane.up_in_model, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  std::vector<double> tilts;
  tilts.reserve(world_from_robot_in_model.size());
  for (const Eigen::Matrix3d& r : world_from_robot_in_model)
    tilts.push_back(std::acos(std::clamp(r.col(2).dot(plane.up_in_model), -1.0, 1.0)));
  std::sort(tilts.begin(), tilts.end());
  plane.median_tilt = tilts[tilts.size() / 2];
  plane.max_tilt = tilts.back();
  return plane;
}

double LevelYaw(const GroundPlane& plane, const Eigen::Matrix3d& world_from_robot_in_model) {
  const Eigen::Vector3d forward = plane.level_from_model * world_from_robot_in_model.col(0);
  if (std::hypot(forward.x(), forward.y()) < 1e-9)
    throw Error("ground plane: a camera's forward axis is vertical; no heading");
  return std::atan2(forward.y(), forward.x());
}

}  // namespace slowmark
