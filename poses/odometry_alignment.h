// Aligning a levelled reconstruction to wheel odometry (`poses colmap --align odometry`).
//
// Why not a least-squares similarity onto all odometry positions: odometry drifts. Its heading
// error grows with the distance driven, so late positions bend away, and a global fit turns
// the whole reconstruction to split the difference (on kitti_seq2 with 0.25 deg/m of yaw drift
// and 2 % scale error: 1.9 m median error against GPS/INS). Odometry is exact at its start
// (it defines its own frame there) and its scale error is a constant factor. So:
//   * scale   = the odometry's path length over the reconstruction's, summed over consecutive
//               frame pairs whose step ratio is within 1.5x of the median ratio (so a jump in
//               either does not count);
//   * heading = the circular mean of (odometry yaw - reconstruction yaw) over the frames of the
//               first `anchor_distance` metres driven;
//   * offset  = the component-wise median of (odometry - scaled, rotated reconstruction) over
//               the same frames.
// The odometry's own scale error remains (it is not observable from odometry): positions far
// from the start are off by that share of their distance.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/geometry.h"
#include "poses/similarity.h"

namespace slowmark {

struct OdometryAlignmentOptions {
  double anchor_distance = 2.0;  // m driven from the first frame whose poses fix heading/offset
  void Check() const;            // throws UsageError
};

// level_xy (model units) and level_yaw (rad) per frame, in time order, and the odometry of
// the same frames. Throws Error with fewer than 2 frames or no usable step.
Similarity2 AlignToOdometry(const std::vector<Eigen::Vector2d>& level_xy,
                            const std::vector<double>& level_yaw,
                            const std::vector<Pose2>& odometry,
                            const OdometryAlignmentOptions& options = {});

}  // namespace slowmark
