// The images COLMAP reconstructs, prepared from a recording (issue 23 §2).
//
// COLMAP has no panorama camera. The choice made here:
//   * A pinhole recording is given to COLMAP as it is (hard links to its images), with its
//     intrinsics as the starting point: SIMPLE_RADIAL for square pixels without distortion,
//     PINHOLE when fx != fy, OPENCV / FULL_OPENCV when it has lens distortion.
//   * A panorama (or fisheye) recording is cut into `views` pinhole views per frame, evenly
//     spaced in yaw, each `view_fov` wide (neighbours overlap, so matches chain around the
//     circle), at the panorama's own resolution, pitched to its middle row and as tall as its
//     vertical field of view allows. All views share one pinhole camera.
//   * Each view is reconstructed as an image of its own. Their relative rotations are known
//     (robot_from_camera of each view); poses/colmap_poses.cpp combines the registered views
//     of a frame into one robot pose. COLMAP 3.8's mapper has no rig constraint, so the views
//     are not forced together in bundle adjustment; the spread of a frame's views is reported
//     instead.
//   * Names are "<frame id, 6 digits>_<view>.<ext>", so COLMAP's sequential matcher, which
//     follows name order, sees the views of one frame next to each other and then the next
//     frame's.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/progress.h"
#include "core/recording.h"

namespace slowmark {

struct ColmapInputOptions {
  int views = 4;                 // pinhole views cut from each panorama / fisheye frame
  double view_fov = 1.7453292519943295;  // rad, horizontal field of view of each view (100 deg)
  int jpeg_quality = 95;         // of the cut views
  void Check() const;            // throws UsageError
};

struct ColmapInputImage {
  size_t frame_index = 0;        // into Recording::frames
  int view = 0;                  // 0 .. views_per_frame - 1
  std::string name;              // file name in the image folder, as COLMAP reports it
  Eigen::Matrix3d robot_from_camera = Eigen::Matrix3d::Identity();
};

struct ColmapInput {
  CameraModel camera;            // the pinhole camera of every image (slowmark's convention)
  std::string colmap_model;      // SIMPLE_RADIAL, PINHOLE, OPENCV or FULL_OPENCV
  std::vector<double> colmap_params;  // in COLMAP's order and pixel convention (+0.5)
  int views_per_frame = 1;
  bool cut = false;              // views were cut from panoramas / fisheye images
  std::vector<ColmapInputImage> images;

  std::string ColmapParamsText() const;  // "fx,fy,cx,cy[,...]" for --ImageReader.camera_params
};

// Fills `image_dir` (created; must be empty or absent) with the images. Pinhole frames are
// hard-linked (copied when the folder is on another file system); views are cut in parallel.
ColmapInput PrepareColmapInput(const Recording& recording, const std::filesystem::path& image_dir,
                               const ColmapInputOptions& options,
                               const ProgressOptions& progress = DefaultProgressOptions());

// The pinhole camera views are cut with: native resolution of `from`, pitched to its middle
// row, the tallest view that stays inside its vertical field of view (panorama) or 4:3
// (fisheye).
CameraModel CutViewCamera(const CameraModel& from, double view_fov);

}  // namespace slowmark
