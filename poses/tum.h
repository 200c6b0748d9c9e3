// TUM trajectories in and out (docs/design.md §4, §5 poses; issue 23 §3), so that evo and other
// trajectory tools read slowmark's truth, odometry and estimates, and so that RTK GPS,
// motion capture or KITTI poses come in.
//
// Format (TUM RGB-D benchmark): one pose per line, `t x y z qx qy qz qw`, separated by
// spaces or tabs; t in seconds, position in metres, the orientation a quaternion with the
// scalar last. Each row is the pose of a body in the world: world_from_body (the position is
// the body's origin in the world). Lines starting with '#' and blank lines are ignored.
// Readers reject NaN and infinities, times that do not strictly increase, and quaternions
// whose norm is off 1 by more than kTumQuaternionTolerance (within it they are normalised;
// within 1e-12 they are kept as written, so a write -> read round trip is exact). Every error
// names the file, the 1-based line and the field ("poses.tum:7: field 'qw': ...").
//
// Ground plane: the TUM world has z up (x, y span the ground, as slowmark's world). A pose is
// either the robot's body (x forward, y left, z up; TrajectoryFrame::kBody) or the camera's
// (OpenCV: x right, y down, z forward, as KITTI and COLMAP write them; kCamera). Camera poses
// are turned into the robot's (x, y, yaw) through the recording's mounting robot_from_camera.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

constexpr double kTumQuaternionTolerance = 1e-2;  // | |q| - 1 | above this is an error

struct TumPose {
  double t = 0;                                                  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            // m, body origin in world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world_from_body, unit
};

// Reads a TUM file. `lines`, when given, receives the 1-based line of each pose (for callers
// that report later problems). Throws Error (file, line, field) on any bad row; an empty file
// (no pose) is an error too.
std::vector<TumPose> ReadTum(const std::filesystem::path& file, std::vector<long>* lines = nullptr);

// TUM text with a '#' header comment, numbers in the shortest form that reads back exactly.
// `comment` (optional, one line) is written after the column comment.
std::string TumText(const std::vector<TumPose>& poses, const std::string& comment = "");
// Writes TumText atomically. Throws Error when the poses are not finite or t does not
// strictly increase.
void WriteTum(const std::filesystem::path& file, const std::vector<TumPose>& poses,
              const std::string& comment = "");

// Which body a trajectory's poses describe.
enum class TrajectoryFrame { kBody, kCamera };
std::string ToString(TrajectoryFrame frame);
// "body" or "camera"; throws UsageError otherwise.
TrajectoryFrame TrajectoryFrameFromString(const std::string& name);

// The robot's ground-plane pose (robot_in_world) of a TUM pose.
//   kBody:   x, y of the position; yaw the heading of the body's x axis projected on the
//            ground (z is dropped; roll and pitch are ignored).
//   kCamera: x, y of the camera centre (the mounting has no horizontal offset); yaw from the
//            camera's forward (z) axis projected on the ground, minus that axis' azimuth in
//            the robot frame (robot_from_camera). A camera looking (nearly) straight up or
//            down has no usable forward azimuth: then the robot's x axis, world_from_camera
//            * robot_from_cameraᵀ * x, is projected instead.
// Throws Error when the projected axis is vertical (no heading).
Pose2 GroundPoseFromTum(const TumPose& pose, TrajectoryFrame frame,
                        const Eigen::Matrix3d& robot_from_camera);

// The opposite direction: a level robot at `robot_in_world`, time t.
//   kBody:   position (x, y, 0), rotation yaw about z.
//   kCamera: position (x, y, camera_height), rotation Rz(yaw) * robot_from_camera.
TumPose TumFromGroundPose(double t, const Pose2& robot_in_world, TrajectoryFrame frame,
                          const Eigen::Matrix3d& robot_from_camera, double camera_height);

}  // namespace slowmark
