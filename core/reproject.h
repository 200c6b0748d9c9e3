// Reprojection between camera models: what `slowmark reproject` does (issue 2, §2).
//
// Why: real mowers carry a fisheye looking up; the ICIAP paper unwrapped such images into
// panoramas. Photogrammetry (COLMAP) wants pinhole views. The simulator renders panoramas.
//
// How: for every output pixel, Unproject() gives a ray in the output camera, the two
// mountings (robot_from_camera) carry it into the input camera, and Project() gives the
// input pixel. The map is computed once per view and applied to every frame with bilinear
// cv::remap. Output pixels the input cannot see are black. A panorama input wraps
// horizontally, so sampling across its seam is seamless.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/progress.h"

namespace slowmark {

// robot_from_camera of a camera looking along robot heading `yaw` (rad, counter-clockwise,
// 0 = forward) tilted up by `pitch` (rad), upright (image rows parallel to the ground).
Eigen::Matrix3d ViewRotation(double yaw, double pitch);

// A precomputed input-pixel lookup for one (input, output) camera pair.
struct RemapTable {
  cv::Mat map_x, map_y;  // CV_32FC1 of the output size; input pixel coordinates
  int wrap_columns = 0;  // columns of horizontal wrap padding the input needs (panoramas)
};

RemapTable BuildRemapTable(const CameraModel& from, const Eigen::Matrix3d& robot_from_from,
                           const CameraModel& to, const Eigen::Matrix3d& robot_from_to);
// Bilinear resampling; `image` must have the `from` camera's size.
cv::Mat ApplyRemapTable(const cv::Mat& image, const RemapTable& table);

struct ReprojectOptions {
  CameraModelType to = CameraModelType::kPanorama;  // output model: panorama or pinhole
  int width = 0;                 // output width, pixels; 0 = 1440 (panorama) / 640 (pinhole)
  int height = 0;                // output height, pixels; 0 = 240 (panorama) / 480 (pinhole)
  double fov = 0;                // rad; panorama: vertical FOV, pinhole: horizontal; 0 = 60/90 deg
  double elevation = 0;          // rad; panorama: latitude of the middle row; pinhole: pitch up
  std::vector<double> yaws = {0.0};  // rad, CCW from forward; pinhole: one view each
                                     // (panorama: exactly one, the heading of the middle column)
  bool overwrite = false;        // replace an existing output folder
  std::string image_extension = ".jpg";  // ".jpg" or ".png"
  int jpeg_quality = 95;         // 1..100
  void Check() const;            // throws UsageError

  // The output camera these options describe (defaults filled in).
  CameraModel OutputCamera() const;
};

struct ReprojectReport {
  size_t frames = 0;             // frames written
  size_t views = 0;              // views per frame
  CameraModel camera;            // the output camera
  bool truth_copied = false;     // truth.csv carried over (boxes transformed exactly)
  std::string truth_note;        // why truth.csv was dropped, when it was
};

// Reads `in` (ReadRecording, all checks), writes the reprojected recording to `out`
// atomically. The first view is the recording's images/ (recording.json describes its camera
// and robot_from_camera); further pinhole views go to views/<index>/ (see docs/formats.md).
// frames.csv rows are copied with new image names; truth.csv is copied only when its boxes
// map exactly (same model and mounting, affine pixel change), else dropped with a note.
ReprojectReport ReprojectRecording(const std::filesystem::path& in,
                                   const std::filesystem::path& out,
                                   const ReprojectOptions& options,
                                   const ProgressOptions& progress = DefaultProgressOptions());

}  // namespace slowmark
