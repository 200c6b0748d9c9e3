// Camera models: panorama (equirectangular), pinhole (with OpenCV's optional lens distortion)
// and fisheye (OpenCV's model).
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
//   * Pinhole: OpenCV's radial-tangential ("plumb bob") model, as cv::projectPoints with five
//       coefficients {k1, k2, p1, p2, k3}: with x = X/Z, y = Y/Z, r^2 = x^2 + y^2,
//         x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//         y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//       and u = fx x_d + cx, v = fy y_d + cy. All five zero is the ideal pinhole, computed by
//       the undistorted formulas (bit-identical to a pinhole without the field). Valid up to
//       the first radius where the radial part r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops
//       increasing (beyond it the lens folds back; cv::projectPoints gives ghost pixels there).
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
  // Pinhole only: OpenCV's distortion coefficients in OpenCV's order {k1, k2, p1, p2, k3}
  // (dimensionless; the model is in the file comment). Must stay all zero for the others.
  std::array<double, 5> distortion{{0, 0, 0, 0, 0}};

  static CameraModel Panorama(int width, int height, double vertical_fov,
                              double center_elevation = 0.0);
  // Square-pixel pinhole with the given horizontal field of view (rad), centred.
  static CameraModel Pinhole(int width, int height, double horizontal_fov);
  // Pinhole with OpenCV's lens distortion {k1, k2, p1, p2, k3} (a 4-coefficient calibration
  // is {k1, k2, p1, p2, 0}); intrinsics in pixels.
  static CameraModel PinholeWithDistortion(int width, int height, double fx, double fy,
                                           double cx, double cy,
                                           const std::array<double, 5>& distortion);
  static CameraModel Fisheye(int width, int height, double fx, double fy, double cx, double cy,
                             const std::array<double, 4>& k);

  // Throws UsageError on non-positive size or intrinsics, non-finite values, or distortion
  // on a model other than the pinhole.
  void Check() const;
  // True when a pinhole has any non-zero distortion coefficient.
  bool HasDistortion() const;

  // Projects a direction in the camera frame (need not be unit). Returns false when the
  // model cannot image it (behind a pinhole, beyond a distorted pinhole's fold radius, beyond
  // the first angle where the fisheye's theta_d(theta) stops increasing, zero vector);
  // the pixel may still lie outside the image: use Contains().
  bool Project(const Eigen::Vector3d& ray_in_camera, Eigen::Vector2d* pixel) const;
  // Unit ray in the camera frame through the pixel (any pixel, also outside the image).
  // Fisheye: a pixel farther out than the lens's largest theta_d gives the ray at the edge
  // of its increasing range (no ray projects there).
  // Distorted pinhole: inverts the distortion by Newton's method (started from the radial
  // inverse), to a residual below 1e-15 in normalised coordinates (~1e-12 px) for realistic
  // lenses; Project(Unproject(p)) == p within 1e-9 px inside the image. A pixel farther out
  // than the largest radius the lens reaches gives the ray at the fold radius.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  bool Contains(const Eigen::Vector2d& pixel) const;

  // Panorama helpers: pixels per radian of longitude, and u wrapped into [-0.5, width-0.5).
  double PixelsPerRadian() const;
  double WrapU(double u) const;

  // The "camera" object of recording.json. A pinhole writes "distortion" ([k1, k2, p1, p2, k3])
  // only when HasDistortion(), so an undistorted pinhole's JSON is unchanged.
  nlohmann::json ToJson() const;
  // Parses the "camera" object of recording.json; errors name `file` and the field.
  // "distortion" is optional (absent = zero), pinhole only, 5 finite numbers.
  static CameraModel FromJson(const nlohmann::json& j, const std::string& file);
};

}  // namespace slowmark
