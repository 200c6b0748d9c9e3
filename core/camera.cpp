#include "core/camera.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/geometry.h"
#include "core/limits.h"
#include "core/options.h"

namespace slowmark {
namespace {

double DistortTheta(const std::array<double, 4>& k, double theta) {
  const double t2 = theta * theta;
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

double DistortSlope(const std::array<double, 4>& k, double theta) {
  const double t2 = theta * theta;
  return 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
}

constexpr double kThetaStep = 0.02;  // rad, scan step for the lens's increasing range

// True when theta_d(t) increases on [0, theta] (and theta <= pi): the lens images the ray
// at theta at a pixel no smaller angle shares.
bool InIncreasingRange(const std::array<double, 4>& k, double theta) {
  if (theta > kPi) return false;
  for (double t = 0; t < theta; t += kThetaStep)
    if (!(DistortSlope(k, t) > 0)) return false;
  return DistortSlope(k, theta) > 0;
}

// Inverts DistortTheta on its increasing range: scans for a bracket, then safeguarded
// Newton. theta_d beyond the range's maximum gives the range's end.
double UndistortTheta(const std::array<double, 4>& k, double theta_d) {
  double lo = 0, hi = 0;
  for (;;) {
    const double next = std::min(hi + kThetaStep, kPi);
    if (!(DistortSlope(k, next) > 0)) return hi;  // past the fold: the edge of the range
    lo = hi;
    hi = next;
    if (DistortTheta(k, hi) >= theta_d) break;
    if (hi >= kPi) return kPi;
  }
  double theta = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double f = DistortTheta(k, theta) - theta_d;
    if (f > 0) hi = theta;
    else lo = theta;
    double next = theta - f / DistortSlope(k, theta);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - theta) < 1e-15) return next;
    theta = next;
  }
  return theta;
}

// --- Distorted pinhole (OpenCV's radial-tangential model, d = {k1, k2, p1, p2, k3}) ---

// Radial factor 1 + k1 s + k2 s^2 + k3 s^3 at s = r^2.
double RadialFactor(const std::array<double, 5>& d, double s) {
  return 1 + s * (d[0] + s * (d[1] + s * d[4]));
}

// d/dr of the radial part r * RadialFactor(r^2), as a function of s = r^2.
double RadialSlope(const std::array<double, 5>& d, double s) {
  return 1 + s * (3 * d[0] + s * (5 * d[1] + s * 7 * d[4]));
}

// True when the radial part r (1 + k1 r^2 + k2 r^4 + k3 r^6) increases on [0, sqrt(s)]: the
// slope, a cubic in s that is 1 at 0, stays positive at s and at its critical points in (0, s).
bool RadialIncreasing(const std::array<double, 5>& d, double s) {
  if (!(RadialSlope(d, s) > 0)) return false;
  // Critical points: 3 k1 + 10 k2 c + 21 k3 c^2 = 0.
  const double a = 21 * d[4], b = 10 * d[1], c = 3 * d[0];
  const auto positive_if_inside = [&](double x) {
    return !(x > 0 && x < s) || RadialSlope(d, x) > 0;
  };
  if (a == 0) return b == 0 || positive_if_inside(-c / b);
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return true;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  return positive_if_inside(q / a) && (q == 0 || positive_if_inside(c / q));
}

Eigen::Vector2d Distort(const std::array<double, 5>& d, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = RadialFactor(d, r2);
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

// Jacobian of Distort at (x, y).
Eigen::Matrix2d DistortJacobian(const std::array<double, 5>& d, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = RadialFactor(d, r2);
  const double slope = d[0] + r2 * (2 * d[1] + r2 * 3 * d[4]);  // d radial / d r2
  Eigen::Matrix2d j;
  j << radial + 2 * x * x * slope + 2 * d[2] * y + 6 * d[3] * x,
      2 * x * y * slope + 2 * d[2] * x + 2 * d[3] * y,
      2 * x * y * slope + 2 * d[2] * x + 2 * d[3] * y,
      radial + 2 * y * y * slope + 6 * d[2] * y + 2 * d[3] * x;
  return j;
}

constexpr double kMaxPinholeRadius = 1e6;  // tan of ~89.99994 deg: the search's end

// Inverts the radial part r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) on its increasing range:
// doubles a bracket, bisects for the fold when it passes one, then safeguarded Newton.
// r_d beyond the largest radius the lens reaches gives the fold radius; *at_edge says so.
double UndistortRadius(const std::array<double, 5>& d, double r_d, bool* at_edge) {
  *at_edge = false;
  const auto radial = [&](double r) { return r * RadialFactor(d, r * r); };
  double lo = 0, hi = std::max(r_d, 1e-3);
  for (;;) {
    if (!RadialIncreasing(d, hi * hi)) {
      double inside = lo, outside = hi;  // bisect for the fold radius
      for (int it = 0; it < 200 && outside - inside > 1e-15 * outside; ++it) {
        const double mid = 0.5 * (inside + outside);
        (RadialIncreasing(d, mid * mid) ? inside : outside) = mid;
      }
      if (radial(inside) <= r_d) {
        *at_edge = true;
        return inside;
      }
      hi = inside;
      break;
    }
    if (radial(hi) >= r_d) break;
    if (hi >= kMaxPinholeRadius) return hi;
    lo = hi;
    hi = std::min(2 * hi, kMaxPinholeRadius);
  }
  double r = std::clamp(r_d, lo, hi);
  for (int it = 0; it < 100; ++it) {
    const double f = radial(r) - r_d;
    if (f > 0) hi = r;
    else lo = r;
    double next = r - f / RadialSlope(d, r * r);
    if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - r) <= 1e-16 * (1 + r)) return next;
    r = next;
  }
  return r;
}

// Normalised undistorted coordinates (x, y) with Distort(x, y) == (a, b): the radial inverse
// along (a, b)'s direction, then Newton steps on the full model (tangential terms are small
// for real lenses, so it converges in a few steps); keeps the iterate of least residual.
Eigen::Vector2d Undistort(const std::array<double, 5>& d, double a, double b) {
  const double r_d = std::hypot(a, b);
  if (r_d == 0 && d[2] == 0 && d[3] == 0) return {0, 0};
  bool at_edge = false;
  const double r = r_d > 0 ? UndistortRadius(d, r_d, &at_edge) : 0;
  Eigen::Vector2d xy = r_d > 0 ? Eigen::Vector2d(a * r / r_d, b * r / r_d) : Eigen::Vector2d(0, 0);
  if (at_edge) return xy;
  const Eigen::Vector2d target(a, b);
  Eigen::Vector2d best = xy;
  double best_residual = (Distort(d, xy.x(), xy.y()) - target).norm();
  for (int it = 0; it < 20 && best_residual > 1e-16 * (1 + r_d); ++it) {
    const Eigen::Vector2d f = Distort(d, xy.x(), xy.y()) - target;
    const Eigen::Matrix2d jac = DistortJacobian(d, xy.x(), xy.y());
    const double det = jac(0, 0) * jac(1, 1) - jac(0, 1) * jac(1, 0);
    const Eigen::Vector2d step(( jac(1, 1) * f.x() - jac(0, 1) * f.y()) / det,
                               (-jac(1, 0) * f.x() + jac(0, 0) * f.y()) / det);
    if (!step.allFinite()) break;
    xy -= step;
    const double residual = (Distort(d, xy.x(), xy.y()) - target).norm();
    if (!(residual < best_residual)) break;
    best = xy;
    best_residual = residual;
  }
  return best;
}

double GetNumber(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) ThrowAt(file, 0, std::string("camera.") + key, "missing");
  if (!j[key].is_number()) ThrowAt(file, 0, std::string("camera.") + key, "must be a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) ThrowAt(file, 0, std::string("camera.") + key, "must be finite");
  return v;
}
int GetSize(const nlohmann::json& j, const char* key, const std::string& file) {
  const double v = GetNumber(j, key, file);
  if (!j[key].is_number_integer() || v < 1 || v > kMaxImageSide)
    ThrowAt(file, 0, std::string("camera.") + key,
            "must be an integer in 1.." + std::to_string(kMaxImageSide) + " pixels");
  return int(v);
}
}  // namespace

std::string ToString(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPanorama: return "panorama";
    case CameraModelType::kPinhole: return "pinhole";
    case CameraModelType::kFisheye: return "fisheye";
  }
  return "unknown";
}

CameraModelType CameraModelTypeFromString(const std::string& name) {
  if (name == "panorama") return CameraModelType::kPanorama;
  if (name == "pinhole") return CameraModelType::kPinhole;
  if (name == "fisheye") return CameraModelType::kFisheye;
  throw UsageError("unknown camera model '" + name + "' (expected panorama, pinhole or fisheye)");
}

CameraModel CameraModel::Panorama(int width, int height, double vertical_fov,
                                  double center_elevation) {
  CameraModel c;
  c.type = CameraModelType::kPanorama;
  c.width = width;
  c.height = height;
  c.vertical_fov = vertical_fov;
  c.center_elevation = center_elevation;
  c.Check();
  return c;
}

CameraModel CameraModel::Pinhole(int width, int height, double horizontal_fov) {
  CameraModel c;
  c.type = CameraModelType::kPinhole;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * horizontal_fov);
  c.cx = 0.5 * width - 0.5;
  c.cy = 0.5 * height - 0.5;
  c.Check();
  return c;
}

CameraModel CameraModel::PinholeWithDistortion(int width, int height, double fx, double fy,
                                               double cx, double cy,
                                               const std::array<double, 5>& distortion) {
  CameraModel c;
  c.type = CameraModelType::kPinhole;
  c.width = width;
  c.height = height;
  c.fx = fx;
  c.fy = fy;
  c.cx = cx;
  c.cy = cy;
  c.distortion = distortion;
  c.Check();
  return c;
}

CameraModel CameraModel::Fisheye(int width, int height, double fx, double fy, double cx,
                                 double cy, const std::array<double, 4>& k) {
  CameraModel c;
  c.type = CameraModelType::kFisheye;
  c.width = width;
  c.height = height;
  c.fx = fx;
  c.fy = fy;
  c.cx = cx;
  c.cy = cy;
  c.k = k;
  c.Check();
  return c;
}

void CameraModel::Check() const {
  CheckOption(width > 0, "CameraModel", "width", "must be > 0", width);
  CheckOption(height > 0, "CameraModel", "height", "must be > 0", height);
  if (type == CameraModelType::kPanorama) {
    CheckOption(vertical_fov > 0 && vertical_fov <= kPi, "CameraModel", "vertical_fov",
                "must be in (0, pi] rad", vertical_fov);
    CheckOption(std::abs(center_elevation) + 0.5 * vertical_fov <= 0.5 * kPi + 1e-9,
                "CameraModel", "center_elevation", "must keep the image within +-pi/2",
                center_elevation);
  } else {
    CheckOption(fx > 0 && std::isfinite(fx), "CameraModel", "fx", "must be > 0", fx);
    CheckOption(fy > 0 && std::isfinite(fy), "CameraModel", "fy", "must be > 0", fy);
    CheckOption(std::isfinite(cx), "CameraModel", "cx", "must be finite", cx);
    CheckOption(std::isfinite(cy), "CameraModel", "cy", "must be finite", cy);
    for (double ki : k) CheckOption(std::isfinite(ki), "CameraModel", "k", "must be finite", ki);
  }
  for (double di : distortion) {
    CheckOption(std::isfinite(di), "CameraModel", "distortion", "must be finite", di);
    CheckOption(di == 0 || type == CameraModelType::kPinhole, "CameraModel", "distortion",
                "must be zero for a panorama or fisheye (the fisheye's lens is k)", di);
  }
}

bool CameraModel::HasDistortion() const {
  if (type != CameraModelType::kPinhole) return false;
  for (double di : distortion)
    if (di != 0) return true;
  return false;
}

double CameraModel::PixelsPerRadian() const { return width / (2 * kPi); }

double CameraModel::WrapU(double u) const {
  return WrapX(u + 0.5, double(width)) - 0.5;
}

bool CameraModel::Project(const Eigen::Vector3d& ray, Eigen::Vector2d* pixel) const {
  const double n = ray.norm();
  if (!(n > 0)) return false;
  switch (type) {
    case CameraModelType::kPanorama: {
      const double lon = std::atan2(ray.x(), ray.z());
      const double lat = std::atan2(-ray.y(), std::hypot(ray.x(), ray.z()));
      const double u = (lon / (2 * kPi) + 0.5) * width - 0.5;
      const double v = (center_elevation + 0.5 * vertical_fov - lat) / vertical_fov * height - 0.5;
      *pixel = {WrapU(u), v};
      return true;
    }
    case CameraModelType::kPinhole: {
      if (ray.z() <= 1e-12 * n) return false;
      if (!HasDistortion()) {
        *pixel = {fx * ray.x() / ray.z() + cx, fy * ray.y() / ray.z() + cy};
        return true;
      }
      const double x = ray.x() / ray.z(), y = ray.y() / ray.z();
      if (!RadialIncreasing(distortion, x * x + y * y)) return false;
      const Eigen::Vector2d xy_d = Distort(distortion, x, y);
      *pixel = {fx * xy_d.x() + cx, fy * xy_d.y() + cy};
      return true;
    }
    case CameraModelType::kFisheye: {
      const double r = std::hypot(ray.x(), ray.y());
      const double theta = std::atan2(r, ray.z());
      const double theta_d = DistortTheta(k, theta);
      // Beyond the range where the lens polynomial increases, pixels stop being unique.
      if (!InIncreasingRange(k, theta)) return false;
      if (r < 1e-15 * n) {
        *pixel = {cx, cy};
        return true;
      }
      *pixel = {fx * theta_d * ray.x() / r + cx, fy * theta_d * ray.y() / r + cy};
      return true;
    }
  }
  return false;
}

Eigen::Vector3d CameraModel::Unproject(const Eigen::Vector2d& pixel) const {
  switch (type) {
    case CameraModelType::kPanorama: {
      const double lon = ((pixel.x() + 0.5) / width - 0.5) * 2 * kPi;
      const double lat = center_elevation + 0.5 * vertical_fov - (pixel.y() + 0.5) / height * vertical_fov;
      return {std::cos(lat) * std::sin(lon), -std::sin(lat), std::cos(lat) * std::cos(lon)};
    }
    case CameraModelType::kPinhole: {
      if (!HasDistortion())
        return Eigen::Vector3d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0).normalized();
      const Eigen::Vector2d xy = Undistort(distortion, (pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
      return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
    }
    case CameraModelType::kFisheye: {
      const double a = (pixel.x() - cx) / fx, b = (pixel.y() - cy) / fy;
      const double theta_d = std::hypot(a, b);
      if (theta_d < 1e-15) return {0, 0, 1};
      const double theta = UndistortTheta(k, theta_d);
      const double s = std::sin(theta);
      return {s * a / theta_d, s * b / theta_d, std::cos(theta)};
    }
  }
  return {0, 0, 1};
}

bool CameraModel::Contains(const Eigen::Vector2d& p) const {
  return p.x() >= -0.5 && p.x() < width - 0.5 && p.y() >= -0.5 && p.y() < height - 0.5;
}

nlohmann::json CameraModel::ToJson() const {
  nlohmann::json j;
  j["model"] = ToString(type);
  j["width"] = width;
  j["height"] = height;
  if (type == CameraModelType::kPanorama) {
    j["vertical_fov"] = vertical_fov;
    j["center_elevation"] = center_elevation;
  } else {
    j["fx"] = fx;
    j["fy"] = fy;
    j["cx"] = cx;
    j["cy"] = cy;
    if (type == CameraModelType::kFisheye) j["k"] = {k[0], k[1], k[2], k[3]};
    if (HasDistortion())
      j["distortion"] = {distortion[0], distortion[1], distortion[2], distortion[3], distortion[4]};
  }
  return j;
}

CameraModel CameraModel::FromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) ThrowAt(file, 0, "camera", "must be an object");
  if (!j.contains("model") || !j["model"].is_string())
    ThrowAt(file, 0, "camera.model", "missing or not a string");
  CameraModel c;
  try {
    c.type = CameraModelTypeFromString(j["model"].get<std::string>());
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "camera.model", e.what());
  }
  c.width = GetSize(j, "width", file);
  c.height = GetSize(j, "height", file);
  if (c.type == CameraModelType::kPanorama) {
    c.vertical_fov = GetNumber(j, "vertical_fov", file);
    c.center_elevation = j.contains("center_elevation") ? GetNumber(j, "center_elevation", file) : 0.0;
  } else {
    c.fx = GetNumber(j, "fx", file);
    c.fy = GetNumber(j, "fy", file);
    c.cx = GetNumber(j, "cx", file);
    c.cy = GetNumber(j, "cy", file);
    if (c.type == CameraModelType::kFisheye) {
      if (!j.contains("k") || !j["k"].is_array() || j["k"].size() != 4)
        ThrowAt(file, 0, "camera.k", "must be an array of 4 numbers");
      for (int i = 0; i < 4; ++i) {
        if (!j["k"][i].is_number()) ThrowAt(file, 0, "camera.k", "must be an array of 4 numbers");
        c.k[i] = j["k"][i].get<double>();
      }
    }
  }
  if (j.contains("distortion")) {
    if (c.type != CameraModelType::kPinhole)
      ThrowAt(file, 0, "camera.distortion",
              "only the pinhole model has it (the fisheye's lens is k)");
    const nlohmann::json& d = j["distortion"];
    const char* shape = "must be an array of 5 finite numbers [k1, k2, p1, p2, k3]";
    if (!d.is_array() || d.size() != 5) ThrowAt(file, 0, "camera.distortion", shape);
    for (int i = 0; i < 5; ++i) {
      if (!d[i].is_number() || !std::isfinite(d[i].get<double>()))
        ThrowAt(file, 0, "camera.distortion",
                std::string(shape) + " (element " + std::to_string(i) + " is not)");
      c.distortion[i] = d[i].get<double>();
    }
  }
  try {
    c.Check();
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "camera", e.what());
  }
  return c;
}

}  // namespace slowmark
