// `slowmark poses colmap`: ground truth for a real recording from COLMAP (issue 23 §2;
// docs/design.md §5 poses; the ICIAP paper took its positions from photogrammetry).
//
// Pipeline, one named stage each:
//   1. input      the recording's images for COLMAP (poses/colmap_input.h: pinhole as is,
//                 panoramas cut into pinhole views);
//   2. colmap     feature extraction and sequential matching on the CPU, then mapping, as a
//                 child process (poses/colmap_runner.h). A robot driving forward often defeats
//                 the mapper's default initialisation ("No good initial image pair found"):
//                 when it registers under half the images, mapping is retried with settings
//                 chosen for forward motion (kForwardInit below) and the larger model kept;
//                 or `model` imports an existing sparse model instead;
//   3. combine    each frame's registered views into one robot pose in the model's frame:
//                 world_from_robot = world_from_camera * robot_from_cameraᵀ (the chordal mean
//                 over views), position = the camera centre;
//   4. level      the ground plane from the cameras' orientations (poses/ground_plane.h);
//   5. align      a planar similarity (scale, heading, offset): onto the odometry's start and
//                 path length (poses/odometry_alignment.h: odometry drifts), or by RANSAC +
//                 Umeyama onto the recording's truth; or the metric scale and frame of the
//                 AprilTag boards (poses/tag_scale.h); or none (COLMAP's scale, levelled);
//   6. write      a new recording with x, y, yaw from COLMAP (empty where a frame was not
//                 registered), never overwriting the input, plus colmap/: quality.csv,
//                 poses.json, camera_poses.tum (aligned 3D camera poses), the sparse model
//                 (text) and COLMAP's log. docs/formats.md describes them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/progress.h"
#include "poses/colmap_input.h"
#include "poses/odometry_alignment.h"
#include "poses/tag_scale.h"

namespace slowmark {

enum class PoseAlignment { kAuto, kOdometry, kTruth, kTags, kNone };
std::string ToString(PoseAlignment alignment);
PoseAlignment PoseAlignmentFromString(const std::string& name);  // throws UsageError

// COLMAP mapper initialisation for forward motion (its defaults: 16 deg, 0.95, 100): a pair
// of frames one behind the other has little triangulation angle and its epipole inside the
// image, which the defaults reject.
struct ForwardInit {
  static constexpr double kMinTriAngle = 4.0;        // deg, Mapper.init_min_tri_angle
  static constexpr double kMaxForwardMotion = 0.99;  // Mapper.init_max_forward_motion
  static constexpr int kMinNumInliers = 50;          // Mapper.init_min_num_inliers
};

struct ColmapPosesOptions {
  std::string colmap = "colmap";          // the COLMAP executable
  PoseAlignment align = PoseAlignment::kAuto;  // auto: odometry when the recording has it
  ColmapInputOptions input;               // how panoramas are cut
  TagScaleOptions tags;                   // --align tags: tag size and detector
  OdometryAlignmentOptions odometry;      // --align odometry: the anchor at the start
  int overlap = 10;                       // frames matched with each frame (sequential)
  std::filesystem::path vocab_tree;       // enables loop detection with this vocabulary tree
  std::string init = "auto";              // auto | default | forward (mapper initialisation)
  double align_threshold = 1.0;           // m, residual of an inlier (truth: RANSAC's threshold)
  bool fix_intrinsics = false;            // hold recording.json's intrinsics in bundle
                                          // adjustment (default: COLMAP refines the focal
                                          // length and distortion from them, as it does by
                                          // default; on kitti_seq2 that is 4x more accurate)
  int num_threads = -1;                   // COLMAP threads; -1 = all cores
  std::filesystem::path model;            // import this sparse model instead of running COLMAP
  bool keep_work = false;                 // keep COLMAP's database and image copies
  bool overwrite = false;                 // replace an existing output folder
  uint64_t random_seed = 1;               // RANSAC sampling
  void Check() const;                     // throws UsageError
};

struct ColmapPosesReport {
  std::string colmap_version;
  size_t frames = 0;
  size_t registered_frames = 0;
  size_t images = 0;                      // images given to COLMAP (frames x views)
  size_t registered_images = 0;
  std::string mapper_init;                // "default" or "forward"
  PoseAlignment align = PoseAlignment::kNone;
  double scale = 1;                       // m per model unit (1 with align none)
  size_t inliers = 0;                     // frames within align_threshold
  std::vector<TriangulatedTag> tags;      // --align tags: the tags triangulated (model frame)
  double tag_side_spread = 0;             // --align tags: (max - min) / median side
  double median_residual = 0;             // m, alignment residual over registered frames
  double max_residual = 0;                // m
  double median_reprojection_error = 0;   // px, over registered images
  double median_tilt_deg = 0;             // cameras' up against the fitted ground normal
  double colmap_seconds = 0;              // in COLMAP
  double own_seconds = 0;                 // in slowmark (input, combine, align, write)
  std::vector<std::string> warnings;

  void Print(std::ostream& out) const;
};

ColmapPosesReport ComputeColmapPoses(const std::filesystem::path& recording,
                                     const std::filesystem::path& out,
                                     const ColmapPosesOptions& options,
                                     const ProgressOptions& progress = DefaultProgressOptions());

}  // namespace slowmark
