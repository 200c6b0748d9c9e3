// Timed poses on the ground plane from files (issue 23 §1; `slowmark import --odometry/--truth`):
// SE(2) interpolation at a frame's time, odometry files (CSV t,x,y,yaw or TUM) and timestamps
// files. Errors are slowmark::Error naming the file, the 1-based line and the field.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/geometry.h"
#include "poses/tum.h"

namespace slowmark {

struct TimedPose2 {
  double t = 0;  // s
  Pose2 pose;    // m, m, rad
};

// Pose at time t from samples with strictly increasing t: the relative motion between the
// two bracketing samples, a = samples[i], b = samples[i+1], is interpolated on SE(2)'s
// geodesic (a constant-curvature arc): pose = a * exp(s * log(a⁻¹ b)), s = (t - ta)/(tb - ta),
// the rotation by the shortest arc (|Δyaw| <= pi). Exact at the samples (the sample itself
// is returned). The yaw is a.yaw + s * Δyaw, not wrapped, so unwrapped input stays
// continuous. nullopt outside [t_first, t_last]: never extrapolated.
std::optional<Pose2> InterpolatePose2(const std::vector<TimedPose2>& samples, double t);

// An odometry file: a CSV with a header holding t,x,y,yaw (other columns ignored), or a TUM
// trajectory (told apart by a comma on the first data line), converted to the ground plane
// with GroundPoseFromTum(frame, robot_from_camera). Errors name file, line and field
// (NaN, non-increasing t).
std::vector<TimedPose2> ReadPoseFile(const std::filesystem::path& file, TrajectoryFrame frame,
                                     const Eigen::Matrix3d& robot_from_camera);

// Times from a timestamps file: one number per line ('#' comments and blank lines skipped),
// or a CSV whose header has a 't' column. Strictly increasing, finite; errors name the line.
// `lines` receives the 1-based line of each time.
std::vector<double> ReadTimestamps(const std::filesystem::path& file,
                                   std::vector<long>* lines = nullptr);

}  // namespace slowmark
