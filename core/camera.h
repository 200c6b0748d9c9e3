// Camera models: panorama (equirectangular), pinhole and fisheye (OpenCV's model).
//
// Why: the simulator renders panoramas; real mowers carry fisheye cameras (the ICIAP
// paper unwrapped them into panoramas); photogrammetry (COLMAP) wants pinhole views.
// `slowmark reproject` converts between them through Project/Unproject.
//
// Frames and units:
//   * Camera frame is OpenCV's: x right, y down, z forward (optical axis). Metres, radians.
//   * Pixel coordinates have pixel centres at integers: pixel (0,0) covers [-0.5,0.5)^2.
//   * Panorama: column u maps to longitude lon = atan2(x, z) (positive to the right),
//       u = (lon / 2pi + 0.5) * width - 0.5, so the forward direction is the middle column
//       and the seam (straight behind) is at u = -0.5 == width - 0.5. Row v maps to latitude
//       lat = atan2(-y, hypot(x, z)) (positive up):
//       v = (center_elevation + vertical_fov/2 - lat) / vertical_fov * height - 0.5.
//   * Fisheye: OpenCV's cv::fisheye model, theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8)
//       with theta the angle to the optical axis; valid beyond 90 degrees (theta up to pi).
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>

namespace slowmark {

enum class CameraModelType { kPanorama, kPinhole, kFisheye };

std::string ToString(CameraModelType type);
// Throws UsageError for anything but "panorama", "pinhole", "fisheye".
CameraModelType CameraModelTypeFromString(const std::string& name);

struct CameraModel {
  CameraModelType type = CameraModelType::kPanorama;
  int width = 1440;   // image width, pixels
  int height = 240;   // image height, pixels
  // Panorama only.
  double vertical_fov = 1.0471975511965976;  // rad, rows span this latitude range (60 deg)
  double center_elevation = 0.0;             // rad, latitude of the image's middle
  // Pinhole and fisheye.
  double fx = 0, fy = 0, cx = 0, cy = 0;     // pixels
  std::array<double, 4> k{{0, 0, 0, 0}};     // fisheye distortion k1..k4 (pinhole: unused)

  static CameraModel Panorama(int width, int height, double vertical_fov,
                              double center_elevation = 0.0);
  // Square-pixel pinhole with the given horizontal field of view (rad), centred.
  static CameraModel Pinhole(int width, int height, double horizontal_fov);
  static CameraModel Fisheye(int width, int height, double fx, double fy, double cx, double cy,
                             const std::array<double, 4>& k);

  void Check() const;  // throws UsageError on non-positive size or intrinsics

  // Projects a direction in the camera frame (need not be unit). Returns false when the
  // model cannot image it (behind a pinhole, beyond the first angle where the fisheye's
  // theta_d(theta) stops increasing, zero vector);
  // the pixel may still lie outside the image: use Contains().
  bool Project(const Eigen::Vector3d& ray_in_camera, Eigen::Vector2d* pixel) const;
  // Unit ray in the camera frame through the pixel (any pixel, also outside the image).
  // Fisheye: a pixel farther out than the lens's largest theta_d gives the ray at the edge
  // of its increasing range (no ray projects there).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  bool Contains(const Eigen::Vector2d& pixel) const;

  // Panorama helpers: pixels per radian of longitude, and u wrapped into [-0.5, width-0.5).
  double PixelsPerRadian() const;
  double WrapU(double u) const;

  nlohmann::json ToJson() const;
  // Parses the "camera" object of recording.json; errors name `file` and the field.
  static CameraModel FromJson(const nlohmann::json& j, const std::string& file);
};

}  // namespace slowmark
