// The ground plane of a reconstruction, from the cameras' orientations (issue 23 §2).
//
// Why: a COLMAP model has an arbitrary frame. A ground robot's camera is mounted at a known
// orientation (recording.json's robot_from_camera), so each registered camera says where
// "up" is: the robot's z axis, world_from_camera * robot_from_cameraᵀ * e_z. Their mean is the
// plane's normal. Unlike a plane fitted to the camera centres, this works for a straight
// drive, whose centres lie on a line, and for a drive up a gentle slope.
//
// Frames: the input rotations are world_from_robot in the model's frame; the levelling
// rotation takes model-frame vectors to a frame whose z is that mean up (a "level" frame,
// with its x, y on the ground). Its rotation about z is the smallest that does this; the
// planar alignment that follows (poses/similarity.h, Similarity2) fixes the heading.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

struct GroundPlane {
  Eigen::Matrix3d level_from_model = Eigen::Matrix3d::Identity();
  Eigen::Vector3d up_in_model = Eigen::Vector3d::UnitZ();  // unit
  double median_tilt = 0;  // rad, median angle between a camera's up and the mean up
  double max_tilt = 0;     // rad
};

// Throws Error when the list is empty or the up axes cancel (no consistent up).
GroundPlane FitGroundPlane(const std::vector<Eigen::Matrix3d>& world_from_robot_in_model);

// The robot's heading in the level frame: its x axis, levelled and projected on the plane
// (rad, CCW from the level frame's x). Throws Error when the axis is vertical.
double LevelYaw(const GroundPlane& plane, const Eigen::Matrix3d& world_from_robot_in_model);

}  // namespace slowmark
