// Where a landmark is on the ground plane and how large it looks, fitted from the mapping run's
// detections and truth poses, and a check that a position estimate agrees with where the
// landmarks appear in the image (issue 22, "flag what it cannot know"; beyond the ICIAP paper).
//
// An SFA estimate far from the mapped area is an extrapolation that the support figures do not
// always catch: two landmarks can agree on the same wrong place. Geometry can: from the true
// position, a landmark's box has a height near size / distance, and two landmarks' boxes lie
// the angle apart that their directions from that position make (whatever the heading).
//
// Units: positions in m (world), bearings in rad (counter-clockwise, robot frame: x forward),
// box heights in px.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/geometry.h"
#include "core/recording.h"

namespace slowmark {

struct LandmarkGeometry {
  Eigen::Vector2d position_in_world = Eigen::Vector2d::Zero();  // m: the least-squares meeting point of the views' rays
  double size_px_m = 0;  // px·m: the median of box height × distance over the mapping views
  long views = 0;        // the views it was fitted on
};

// The bearing of a box's centre column in the robot frame (rad), through the recording's camera
// model and mounting (the box's centre row does not matter for a level camera).
double BearingInRobot(const Box& box, const RecordingInfo& info);

// Fits a landmark's geometry to its views: the boxes seen from the poses `robot_in_world`
// (one per box). The position minimizes the squared distances to the rays robot + t·direction;
// nullopt when there are fewer than 20 views or the rays are close to parallel (the 2 x 2
// system's smaller eigenvalue below 1 % of its larger), where no position is determined.
std::optional<LandmarkGeometry> FitLandmarkGeometry(const std::vector<Pose2>& robot_in_world,
                                                    const std::vector<Box>& boxes, const RecordingInfo& info);

struct GeometryCheckOptions {
  bool enabled = true;
  // A landmark's |log(box height × distance from the estimate / size_px_m)| above this flags
  // the estimate (0.3: 35 % too large or 26 % too small). On sim18 (seed 4100) the fused rows
  // within 0.5 m of the truth had p90 0.18-0.20; those off by more than 1.5 m a median of 0.6-1.4.
  double max_size_log_ratio = 0.3;
  // rad: two landmarks' observed bearing difference against the one from the estimate; above
  // this flags the estimate. Rows within 0.5 m: p90 0.04-0.09 rad.
  double max_bearing_error = 0.2;
  double min_distance_m = 0.3;  // m: distances below this count as this (a box cannot grow without bound)
  void Check() const;
};

// One seen landmark: its fitted geometry and this frame's box.
struct SeenLandmark {
  const LandmarkGeometry* geometry = nullptr;
  Box box;
};

struct GeometryResidual {
  double size_log_ratio = 0;  // the largest over the seen landmarks
  double bearing_error = 0;   // rad, the largest over the pairs
  bool consistent = true;     // both within GeometryCheckOptions' bounds
};

// How well `robot_xy` (m, world) explains the boxes of `seen`.
GeometryResidual CheckGeometry(const Eigen::Vector2d& robot_xy, const std::vector<SeenLandmark>& seen,
                               const RecordingInfo& info, const GeometryCheckOptions& options);

}  // namespace slowmark
