#include "tools/simgarden/renderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/options.h"
#include "tools/simgarden/noise.h"

namespace slowmark::sim {
namespace {
constexpr int kBins = 360;

int AzimuthBin(double x, double y) {
  int b = int(std::floor((std::atan2(y, x) + kPi) / (2 * kPi) * kBins));
  return std::clamp(b, 0, kBins - 1);
}

// Nearest hit among `candidates` (or all primitives when null) and the ground.
void TraceList(const std::vector<Primitive>& prims, const std::vector<int>* candidates,
               const Vec3& o, const Vec3& d, Hit* hit) {
  IntersectGround(o, d, 1e-6, hit);
  if (candidates) {
    for (int i : *candidates)
      if (MayHit(prims[i], o, d, hit->t)) Intersect(prims[i], i, o, d, 1e-6, hit);
  } else {
    for (int i = 0; i < int(prims.size()); ++i)
      if (MayHit(prims[i], o, d, hit->t)) Intersect(prims[i], i, o, d, 1e-6, hit);
  }
}

float SrgbEncode(float x) {
  x = std::min(1.0f, std::max(0.0f, x));
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}
}  // namespace

struct Renderer::Frame {
  std::vector<Primitive> prims;
  std::vector<std::vector<int>> bins;  // per azimuth bin, seen from `origin`
  std::vector<int> dynamic;            // indices of dynamic primitives
  Vec3 origin;
};

void SensorOptions::Check() const {
  CheckOption(exposure_gain > 0, "SensorOptions", "exposure_gain", "must be > 0", exposure_gain);
  CheckOption(blur_sigma >= 0, "SensorOptions", "blur_sigma", "must be >= 0", blur_sigma);
}

Renderer::Renderer(const Scene& scene, const Lighting& lighting) : scene_(scene), light_(lighting) {
  static_count_ = int(scene_.primitives.size());
  BuildShadowGrid();
  BuildAmbientOcclusion();
}

std::vector<Primitive> Renderer::PrimitivesAt(double time) const {
  std::vector<Primitive> prims = scene_.primitives;
  for (const Walker& w : scene_.walkers) {
    double heading = 0;
    const Vec2 p = w.PositionAt(time, &heading);
    const double swing = 0.12 * std::sin(time * w.speed * 5.0);
    auto cylinder = [&](const Vec3& base, double r, double len, int surface) {
      Primitive c;
      c.shape = Shape::kCylinder;
      c.surface = surface;
      c.center = base;
      c.half = Vec3(r, r, len);
      c.Finalize();
      prims.push_back(c);
    };
    const Vec3 side(-std::sin(heading), std::cos(heading), 0), fwd(std::cos(heading), std::sin(heading), 0);
    cylinder(Vec3(p.x(), p.y(), 0) + side * 0.1 + fwd * swing, 0.075, 0.85, w.trousers_surface);
    cylinder(Vec3(p.x(), p.y(), 0) - side * 0.1 - fwd * swing, 0.075, 0.85, w.trousers_surface);
    cylinder(Vec3(p.x(), p.y(), 0.85), 0.19, 0.6, w.shirt_surface);
    Primitive head;
    head.shape = Shape::kEllipsoid;
    head.surface = w.skin_surface;
    head.center = Vec3(p.x(), p.y(), 1.6);
    head.half = Vec3(0.1, 0.1, 0.12);
    head.Finalize();
    prims.push_back(head);
  }
  return prims;
}

void Renderer::BuildShadowGrid() {
  const Vec3 l = light_.to_sun;
  light_u_ = (std::abs(l.z()) > 0.999 ? Vec3::UnitX() : l.cross(Vec3::UnitZ())).normalized();
  light_v_ = l.cross(light_u_).normalized();
  double min_u = 1e30, min_v = 1e30, max_u = -1e30, max_v = -1e30;
  for (const Primitive& p : scene_.primitives) {
    const double u = p.bound_center.dot(light_u_), v = p.bound_center.dot(light_v_);
    min_u = std::min(min_u, u - p.bound_radius);
    max_u = std::max(max_u, u + p.bound_radius);
    min_v = std::min(min_v, v - p.bound_radius);
    max_v = std::max(max_v, v + p.bound_radius);
  }
  if (scene_.primitives.empty()) return;
  grid_min_u_ = min_u;
  grid_min_v_ = min_v;
  grid_nu_ = std::max(1, int(std::ceil((max_u - min_u) / grid_cell_)));
  grid_nv_ = std::max(1, int(std::ceil((max_v - min_v) / grid_cell_)));
  grid_.assign(size_t(grid_nu_) * grid_nv_, {});
  for (int i = 0; i < int(scene_.primitives.size()); ++i) {
    const Primitive& p = scene_.primitives[i];
    if (!p.casts_shadow) continue;
    const double u = p.bound_center.dot(light_u_), v = p.bound_center.dot(light_v_);
    const int u0 = int((u - p.bound_radius - grid_min_u_) / grid_cell_);
    const int u1 = int((u + p.bound_radius - grid_min_u_) / grid_cell_);
    const int v0 = int((v - p.bound_radius - grid_min_v_) / grid_cell_);
    const int v1 = int((v + p.bound_radius - grid_min_v_) / grid_cell_);
    for (int a = std::max(0, u0); a <= std::min(grid_nu_ - 1, u1); ++a)
      for (int b = std::max(0, v0); b <= std::min(grid_nv_ - 1, v1); ++b)
        grid_[size_t(b) * grid_nu_ + a].push_back(i);
  }
}

void Renderer::BuildAmbientOcclusion() {
  const Vec2 lo = scene_.extent_min, hi = scene_.extent_max;
  const int nx = std::max(1, int((hi.x() - lo.x()) / ao_cell_)), ny = std::max(1, int((hi.y() - lo.y()) / ao_cell_));
  ground_ao_ = cv::Mat(ny, nx, CV_32F, cv::Scalar(1.0f));
  constexpr int kRays = 24;
  std::vector<Vec3> dirs;
  for (int k = 0; k < kRays; ++k) {  // cosine-weighted, a fixed spiral
    const double u = (k + 0.5) / kRays, phi = k * 2.399963;
    const double r = std::sqrt(u);
    dirs.push_back(Vec3(r * std::cos(phi), r * std::sin(phi), std::sqrt(1 - u)));
  }
  cv::parallel_for_(cv::Range(0, ny), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y)
      for (int x = 0; x < nx; ++x) {
        const Vec3 o(lo.x() + (x + 0.5) * ao_cell_, lo.y() + (y + 0.5) * ao_cell_, 0.01);
        int blocked = 0;
        for (const Vec3& d : dirs) {
          Hit hit;
          hit.t = 4.0;  // only nearby things darken the lawn
          for (int i = 0; i < int(scene_.primitives.size()); ++i) {
            const Primitive& p = scene_.primitives[i];
            if (p.casts_shadow && MayHit(p, o, d, hit.t) && Intersect(p, i, o, d, 1e-4, &hit)) break;
          }
          if (hit.primitive >= 0) ++blocked;
        }
        ground_ao_.at<float>(y, x) = 1.0f - 0.85f * float(blocked) / kRays;
      }
  });
}

float Renderer::GroundOcclusion(const Vec2& p) const {
  const double fx = (p.x() - scene_.extent_min.x()) / ao_cell_ - 0.5;
  const double fy = (p.y() - scene_.extent_min.y()) / ao_cell_ - 0.5;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= ground_ao_.cols || y0 + 1 >= ground_ao_.rows) return 1.0f;
  const float ax = float(fx - x0), ay = float(fy - y0);
  const float a = ground_ao_.at<float>(y0, x0), b = ground_ao_.at<float>(y0, x0 + 1);
  const float c = ground_ao_.at<float>(y0 + 1, x0), d = ground_ao_.at<float>(y0 + 1, x0 + 1);
  return (a * (1 - ax) + b * ax) * (1 - ay) + (c * (1 - ax) + d * ax) * ay;
}

bool Renderer::InShadow(const Frame& frame, const Vec3& p, int self) const {
  const Vec3& l = light_.to_sun;
  if (!grid_.empty()) {
    const int a = int((p.dot(light_u_) - grid_min_u_) / grid_cell_);
    const int b = int((p.dot(light_v_) - grid_min_v_) / grid_cell_);
    if (a >= 0 && b >= 0 && a < grid_nu_ && b < grid_nv_) {
      for (int i : grid_[size_t(b) * grid_nu_ + a]) {
        if (i == self) continue;
        Hit hit;
        const Primitive& prim = frame.prims[i];
        if (MayHit(prim, p, l, 1e30) && Intersect(prim, i, p, l, 1e-4, &hit)) return true;
      }
    }
  }
  for (int i : frame.dynamic) {
    Hit hit;
    if (MayHit(frame.prims[i], p, l, 1e30) && Intersect(frame.prims[i], i, p, l, 1e-4, &hit)) return true;
  }
  return false;
}

Rgb Renderer::Shade(const Frame& frame, const Vec3& o, const Vec3& d, double pixel_angle) const {
  Hit hit;
  TraceList(frame.prims, &frame.bins[AzimuthBin(d.x(), d.y())], o, d, &hit);
  Rgb backdrop;
  double t_backdrop = 0;
  if (BackdropRadiance(scene_, light_, o, d, hit.t, &backdrop, &t_backdrop)) return backdrop;
  if (hit.t >= 1e29) return SkyRadiance(light_, d);
  const Vec3 p = o + hit.t * d;
  const double cos_i = std::abs(hit.normal.dot(d));
  const double footprint = hit.t * pixel_angle / std::sqrt(std::max(0.05, cos_i));
  float mirror = 0;
  const Rgb albedo = Albedo(scene_, frame.prims, hit, p, footprint, &mirror);
  const Vec3& n = hit.normal;
  const bool foliage = !hit.ground && (scene_.surfaces[frame.prims[hit.primitive].surface].material == Material::kLeaves ||
                                       scene_.surfaces[frame.prims[hit.primitive].surface].material == Material::kHedge);
  double lambert = n.dot(light_.to_sun);
  if (foliage) lambert = 0.65 * lambert + 0.35;  // light through leaves
  Rgb direct = Rgb::Zero();
  if (lambert > 0 && light_.sun.maxCoeff() > 0 && light_.to_sun.z() > 0) {
    const bool shadow = light_.shadows && InShadow(frame, p + n * 1e-3, foliage ? hit.primitive : -1);
    if (!shadow) direct = light_.sun * float(lambert);
  }
  const float ao = hit.ground ? GroundOcclusion(p.head<2>()) : (foliage ? 0.8f : 1.0f);
  const float up = float(0.5 + 0.5 * n.z());
  const Rgb ambient = light_.ambient * (0.35f + 0.65f * up) * ao + light_.bounce * (1.0f - up);
  Rgb rad = albedo.cwiseProduct(direct + ambient);
  if (mirror > 0) {
    const Vec3 r = d - 2 * d.dot(n) * n;
    rad = rad * (1 - mirror) + SkyRadiance(light_, r) * (0.7f * mirror);
  }
  const float haze = 1.0f - std::exp(-float(hit.t) / 400.0f);
  return rad * (1 - haze) + light_.sky_horizon * (0.8f * haze);
}

cv::Mat Renderer::RenderRadiance(const CameraModel& camera, const CameraPose& pose, double time,
                                 int samples, bool parallel) const {
  camera.Check();
  Frame frame;
  frame.prims = PrimitivesAt(time);
  frame.origin = pose.position;
  for (int i = static_count_; i < int(frame.prims.size()); ++i) frame.dynamic.push_back(i);
  frame.bins.assign(kBins, {});
  for (int i = 0; i < int(frame.prims.size()); ++i) {
    const Primitive& p = frame.prims[i];
    const Vec2 rel = (p.bound_center - pose.position).head<2>();
    const double dist = rel.norm();
    if (dist <= p.bound_radius + 1e-6) {
      for (auto& b : frame.bins) b.push_back(i);
      continue;
    }
    const double half = std::asin(std::min(1.0, p.bound_radius / dist));
    const double center = std::atan2(rel.y(), rel.x());
    const int b0 = int(std::floor((center - half + kPi) / (2 * kPi) * kBins)) - 1;
    const int b1 = int(std::floor((center + half + kPi) / (2 * kPi) * kBins)) + 1;
    for (int b = b0; b <= b1; ++b) frame.bins[((b % kBins) + kBins) % kBins].push_back(i);
  }
  const double pixel_angle = camera.type == CameraModelType::kPanorama
                                 ? 2 * kPi / camera.width
                                 : 1.0 / std::max(camera.fx, 1e-9);
  cv::Mat out(camera.height, camera.width, CV_32FC3);
  const int s = std::max(1, samples);
  auto rows = [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y) {
      cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
      for (int x = 0; x < camera.width; ++x) {
        Rgb sum = Rgb::Zero();
        for (int sy = 0; sy < s; ++sy)
          for (int sx = 0; sx < s; ++sx) {
            const Eigen::Vector2d px(x + (sx + 0.5) / s - 0.5, y + (sy + 0.5) / s - 0.5);
            const Vec3 d = (pose.world_from_camera * camera.Unproject(px)).normalized();
            sum += Shade(frame, pose.position, d, pixel_angle / s);
          }
        sum /= float(s * s);
        row[x] = cv::Vec3f(sum.x(), sum.y(), sum.z());
      }
    }
  };
  if (parallel) {
    cv::parallel_for_(cv::Range(0, camera.height), rows, 16);
  } else {
    rows(cv::Range(0, camera.height));
  }
  return out;
}

cv::Mat Renderer::Develop(const cv::Mat& radiance, const SensorOptions& sensor) const {
  sensor.Check();
  cv::Mat img = radiance * (light_.exposure * sensor.exposure_gain);
  if (sensor.blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), sensor.blur_sigma);
  std::mt19937_64 rng(sensor.noise_seed);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const float read = light_.noise_sigma / 255.0f;
  cv::Mat out(img.rows, img.cols, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    const cv::Vec3f* in = img.ptr<cv::Vec3f>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        float v = SrgbEncode(in[x][c]);
        if (sensor.noise) v += gauss(rng) * (read + 0.012f * std::sqrt(std::max(0.0f, v)) * read * 40.0f);
        o[x][2 - c] = cv::saturate_cast<uchar>(v * 255.0f + 0.5f);  // RGB -> BGR
      }
    }
  }
  return out;
}

cv::Mat Renderer::TopDown(double mpp) const {
  const Vec2 lo = scene_.extent_min, hi = scene_.extent_max;
  const int w = int((hi.x() - lo.x()) / mpp), h = int((hi.y() - lo.y()) / mpp);
  Frame frame;
  frame.prims = scene_.primitives;
  frame.bins.assign(1, {});
  for (int i = 0; i < int(frame.prims.size()); ++i) frame.bins[0].push_back(i);
  cv::Mat rad(h, w, CV_32FC3);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y)
      for (int x = 0; x < w; ++x) {
        const Vec3 o(lo.x() + (x + 0.5) * mpp, hi.y() - (y + 0.5) * mpp, 50.0);
        const Vec3 d(0, 0, -1);
        Hit hit;
        TraceList(frame.prims, &frame.bins[0], o, d, &hit);
        Rgb c = SkyRadiance(light_, Vec3::UnitZ());
        if (hit.t < 1e29) {
          const Vec3 p = o + hit.t * d;
          float mirror = 0;
          const Rgb albedo = Albedo(scene_, frame.prims, hit, p, mpp, &mirror);
          const float ao = hit.ground ? GroundOcclusion(p.head<2>()) : 1.0f;
          const float lambert = float(std::max(0.0, hit.normal.dot(Vec3(0.3, 0.3, 0.9).normalized())));
          c = albedo * (0.6f * lambert + 0.5f * ao) * 2.0f;
        }
        rad.at<cv::Vec3f>(y, x) = cv::Vec3f(c.x(), c.y(), c.z());
      }
  });
  SensorOptions sensor;
  sensor.noise = false;
  sensor.blur_sigma = 0;
  return Develop(rad * (1.0 / light_.exposure), sensor);  // the map ignores the condition's gain
}

bool Renderer::Occluded(const Vec3& from, const Vec3& to, double time, double tolerance) const {
  const std::vector<Primitive> prims = PrimitivesAt(time);
  const Vec3 delta = to - from;
  const double dist = delta.norm();
  if (dist <= tolerance) return false;
  const Vec3 d = delta / dist;
  Hit hit;
  hit.t = dist - tolerance;
  for (int i = 0; i < int(prims.size()); ++i)
    if (MayHit(prims[i], from, d, hit.t) && Intersect(prims[i], i, from, d, 1e-6, &hit)) return true;
  return IntersectGround(from, d, 1e-6, &hit);
}

bool ProjectBox(const CameraModel& camera, const CameraPose& pose, const std::vector<Vec3>& corners,
                int edge_samples, Box* box) {
  const Mat3 camera_from_world = pose.world_from_camera.transpose();
  std::vector<Eigen::Vector2d> pts;
  const int n = int(corners.size());
  const int steps = std::max(1, edge_samples);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < steps; ++k) {
      const Vec3 p = corners[i] + (corners[(i + 1) % n] - corners[i]) * (double(k) / steps);
      Eigen::Vector2d px;
      if (!camera.Project(camera_from_world * (p - pose.position), &px)) return false;
      pts.push_back(px);
    }
  const bool pano = camera.type == CameraModelType::kPanorama;
  const double width = camera.width;
  double min_u = 1e30, max_u = -1e30, min_v = 1e30, max_v = -1e30;
  for (auto& px : pts) {
    // unwrap around the first point so a seam-crossing polygon stays contiguous
    const double u = pano ? UnwrapNear(px.x(), pts[0].x(), width) : px.x();
    min_u = std::min(min_u, u);
    max_u = std::max(max_u, u);
    min_v = std::min(min_v, px.y());
    max_v = std::max(max_v, px.y());
  }
  if (pano && min_u < -0.5) {
    min_u += width;
    max_u += width;
  }
  // Box edges sit on pixel borders: a point at pixel centre u covers [u - 0.5, u + 0.5).
  box->x = min_u + 0.5;
  box->y = min_v + 0.5;
  box->w = max_u - min_u;
  box->h = max_v - min_v;
  return true;
}

bool RegionVisible(const Renderer& renderer, const CameraModel& camera, const CameraPose& pose,
                   const std::vector<Vec3>& corners, const Vec3& normal, double time) {
  const Vec3 center = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  if (normal.dot(pose.position - center) <= 0) return false;
  const Mat3 camera_from_world = pose.world_from_camera.transpose();
  for (const Vec3& c : corners) {
    Eigen::Vector2d px;
    if (!camera.Project(camera_from_world * (c - pose.position), &px)) return false;
    if (px.y() < -0.5 || px.y() >= camera.height - 0.5) return false;
    if (camera.type != CameraModelType::kPanorama && !camera.Contains(px)) return false;
  }
  int seen = 0, total = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const double a = (i + 0.5) / 5, b = (j + 0.5) / 5;
      const Vec3 p = corners[0] + (corners[1] - corners[0]) * a + (corners[3] - corners[0]) * b;
      ++total;
      if (!renderer.Occluded(pose.position, p + normal * 0.01, time)) ++seen;
    }
  return 2 * seen >= total;
}

}  // namespace slowmark::sim
