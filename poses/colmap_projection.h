// Projection through a COLMAP camera (COLMAP's camera_models.h formulas) and the reprojection
// error of a reconstructed image: the quality record of `slowmark poses colmap` (issue 23 §2).
// Pixels in COLMAP's convention unless said otherwise (colmap_model.h, "Pixels").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "poses/colmap_model.h"

namespace slowmark {

// Projects a point in the camera frame to a pixel in COLMAP's convention (upper-left
// pixel centre at (0.5, 0.5)), with COLMAP's distortion formulas. Supported models:
// SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV.
// Returns false for a point not in front of the camera (z <= 0) or a non-finite result;
// the pixel may lie outside the image. Throws Error for another model or a wrong
// parameter count.
bool ProjectColmap(const ColmapCamera& camera, const Eigen::Vector3d& point_in_camera,
                   Eigen::Vector2d* pixel);
bool ColmapCanProject(const std::string& model);

// COLMAP pixel -> slowmark pixel (centres at integers): subtracts 0.5.
Eigen::Vector2d SlowmarkPixelFromColmap(const Eigen::Vector2d& pixel_colmap);

// Reprojection error of one image (the per-frame quality record): over the image's
// keypoints that have a 3D point, the distance (pixels) between the keypoint and the
// projected point. Observations whose point is behind the camera are counted apart and
// left out of the error.
struct ColmapReprojectionStats {
  int observations = 0;   // keypoints with a 3D point, projected
  int behind_camera = 0;  // keypoints with a 3D point that did not project
  double mean_error = 0;  // pixels; NaN when observations == 0
  double max_error = 0;   // pixels; NaN when observations == 0
};
// Throws Error when the image, its camera or one of its points is missing from the model.
ColmapReprojectionStats ReprojectionStats(const ColmapModel& model, uint32_t image_id);
// ReprojectionStats(model, image_id).mean_error: pixels, NaN when no keypoint has a point.
double MeanReprojectionError(const ColmapModel& model, uint32_t image_id);

}  // namespace slowmark
