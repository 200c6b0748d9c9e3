// Metric scale and a world frame from AprilTag boards of known size (`poses colmap --align
// tags`; issue 23 §2). For recordings with neither odometry nor a reference trajectory.
//
// Every registered frame's tags are detected (anchors/apriltag_detector.h). Each tag corner
// seen in at least `min_views` frames is triangulated in the model's frame as the point
// nearest, in least squares, to its viewing rays (the camera centre plus the direction
// world_from_camera · Unproject(corner)). A tag's side in model units is the mean of its four
// triangulated edges; metres per unit = tag_size / the median side over the tags.
// The world frame is the lowest-id tag's: origin on the ground below its centre, x along its
// outward normal (towards the cameras that saw it), levelled by the ground plane; so two runs
// in one garden with the boards in place land in the same frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "anchors/apriltag_detector.h"
#include "core/recording.h"

namespace slowmark {

struct TagScaleOptions {
  double tag_size = 0;        // m, side of a tag's black border (outer corners); required
  int min_views = 3;          // frames a tag must be seen in to be triangulated
  AprilTagOptions detector;   // how tags are found
  void Check() const;         // throws UsageError
};

// One frame's camera in the model: its centre and world_from_camera rotation.
struct ModelCamera {
  size_t frame_index = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_from_camera = Eigen::Matrix3d::Identity();
};

struct TriangulatedTag {
  int id = 0;
  int views = 0;
  std::array<Eigen::Vector3d, 4> corners;  // model frame
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit, towards the cameras
  double side = 0;                          // model units, mean edge
  double rms_ray_distance = 0;              // model units: how well the rays meet
};

struct TagScaleResult {
  double metres_per_unit = 0;
  std::vector<TriangulatedTag> tags;        // by id
  double side_spread = 0;                   // (max - min) / median side over tags
};

// The point nearest (least squares) to rays centre_i + s d_i; directions need not be unit.
// Throws Error when the rays are (nearly) parallel.
Eigen::Vector3d NearestPointToRays(const std::vector<Eigen::Vector3d>& centres,
                                   const std::vector<Eigen::Vector3d>& directions);

// Detects the tags in the frames of `cameras` and triangulates them. Throws Error naming
// what is missing when no tag is seen in min_views frames.
TagScaleResult MeasureTagScale(const Recording& recording, const std::vector<ModelCamera>& cameras,
                               const TagScaleOptions& options);

}  // namespace slowmark
