// The camera of a real recording (issue 23 §1; `slowmark import --camera/--calibration`): a spec
// string or a calibration file (OpenCV's YAML/XML or COLMAP's cameras.txt) for images of a
// given size, in slowmark's pixel convention (core/camera.h).
#pragma once

#include <filesystem>
#include <string>

#include "core/camera.h"

namespace slowmark {

// The camera of a spec string (ImportOptions::camera), for images of width x height.
// Angles in the spec are degrees. Throws UsageError naming the spec's field.
CameraModel ParseCameraSpec(const std::string& spec, int width, int height);

// The camera of a calibration file for images of width x height: an OpenCV FileStorage file
// (YAML/XML: camera_matrix, distortion_coefficients {k1, k2, p1, p2[, k3]} (further
// coefficients must be 0), image_width, image_height; a non-zero fisheye_model marks
// cv::fisheye's four coefficients) or a COLMAP cameras.txt (.txt, one camera: SIMPLE_PINHOLE,
// PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV with k4..k6 = 0, OPENCV_FISHEYE; its
// principal point is moved by -0.5 px to slowmark's integer pixel centres). A stated image
// size must match. Errors name the file and field.
CameraModel ReadCalibrationFile(const std::filesystem::path& file, int width, int height);

}  // namespace slowmark
