#include "landmarks/wall_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace slowmark {
namespace {

const Eigen::Vector3d kDown(0, 1, 0);  // camera frame: y down, vertical for a level camera

bool IsPanorama(const CameraModel& c) { return c.type == CameraModelType::kPanorama; }

// x shifted by whole panorama widths to lie within half a width of `ref`.
double Unwrap(const CameraModel& c, double x, double ref) {
  if (!IsPanorama(c)) return x;
  return x - c.width * std::round((x - ref) / c.width);
}

Eigen::Vector3d Along(double angle) { return {std::cos(angle), 0, std::sin(angle)}; }

// Sum of squared pixel distances between the model's corners and the observed ones (TL, TR,
// BR, BL); infinity when a corner cannot be imaged.
double CornerError(const CameraModel& camera, const Eigen::Vector3d& centre, double angle, double side,
                   const std::array<Eigen::Vector2d, 4>& observed) {
  static constexpr double kDu[4] = {-0.5, 0.5, 0.5, -0.5}, kDv[4] = {-0.5, -0.5, 0.5, 0.5};
  const Eigen::Vector3d along = Along(angle);
  double e = 0;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d p;
    if (!camera.Project(centre + side * (kDu[k] * along + kDv[k] * kDown), &p)) return HUGE_VAL;
    const double dx = Unwrap(camera, p.x(), observed[size_t(k)].x()) - observed[size_t(k)].x();
    const double dy = p.y() - observed[size_t(k)].y();
    e += dx * dx + dy * dy;
  }
  return e;
}

// Corners sorted into TL, TR, BR, BL by image position, x unwrapped around the first corner.
std::array<Eigen::Vector2d, 4> SortCorners(const CameraModel& camera, std::array<Eigen::Vector2d, 4> c) {
  for (auto& p : c) p.x() = Unwrap(camera, p.x(), c[0].x());
  std::sort(c.begin(), c.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.y() < b.y(); });
  if (c[0].x() > c[1].x()) std::swap(c[0], c[1]);
  if (c[2].x() < c[3].x()) std::swap(c[2], c[3]);  // bottom: right first, then left
  return c;
}

// The ray to the square's centre: its diagonals' intersection, taken in a pinhole view around
// the corners' mean ray (a perspective image of a square has its centre there, exactly).
std::optional<Eigen::Vector3d> CentreRay(const CameraModel& camera, const std::array<Eigen::Vector2d, 4>& c) {
  const Eigen::Vector2d mean = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  const Eigen::Vector3d z = camera.Unproject(mean).normalized();
  const Eigen::Vector3d x = kDown.cross(z).normalized(), y = z.cross(x);
  Eigen::Vector3d g[4];  // corners as homogeneous points of the pinhole view
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d r = camera.Unproject(c[size_t(k)]);
    const double depth = r.dot(z);
    if (!(depth > 1e-9)) return std::nullopt;
    g[k] = Eigen::Vector3d(r.dot(x) / depth, r.dot(y) / depth, 1);
  }
  const Eigen::Vector3d meet = g[0].cross(g[2]).cross(g[1].cross(g[3]));  // TL-BR and TR-BL
  if (!(std::abs(meet.z()) > 1e-12)) return std::nullopt;
  return (meet.x() / meet.z() * x + meet.y() / meet.z() * y + z).normalized();
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The box of `region` minus `box` (x, y, w, h; x unwrapped around the box's), or nothing.
std::optional<Eigen::Vector4d> BoxResidual(const CameraModel& camera, const TagWall& wall, const Box& box,
                                           const std::array<double, 4>& region) {
  const std::optional<Box> b = WallRegionBox(camera, wall, region[0], region[1], region[2], region[3]);
  if (!b) return std::nullopt;
  return Eigen::Vector4d(Unwrap(camera, b->x, box.x) - box.x, b->y - box.y, b->w - box.w, b->h - box.h);
}

// Gauss-Newton on the region (u, v, w, h) until its projected box is the drawn one. The
// edges' midpoints give the start; they are the box's edges only where each projected edge
// bulges outwards at its middle. On a panorama a horizontal edge above the horizon is highest
// at its middle, so a region wholly above the camera (a window) has its box's bottom at the
// bottom corners, below the bottom edge's midpoint: the start is then too tall (on sim18 the
// shed window's labels were 12 % taller than the truth, docs/results/HISTORY.md, 2026-12-17).
std::optional<std::array<double, 4>> MatchBox(const CameraModel& camera, const TagWall& wall, const Box& box,
                                              std::array<double, 4> region) {
  std::optional<Eigen::Vector4d> r = BoxResidual(camera, wall, box, region);
  if (!r) return std::nullopt;
  for (int it = 0; it < 20 && r->norm() > 1e-3; ++it) {
    Eigen::Matrix4d jac;
    for (int k = 0; k < 4; ++k) {
      std::array<double, 4> q = region;
      const double step = 1e-4 * std::max(region[2], region[3]);
      q[size_t(k)] += step;
      const std::optional<Eigen::Vector4d> rq = BoxResidual(camera, wall, box, q);
      if (!rq) return region;
      jac.col(k) = (*rq - *r) / step;
    }
    const Eigen::Vector4d delta = jac.colPivHouseholderQr().solve(-*r);
    // Halve the step until the residual shrinks (sizes stay positive).
    double t = 1;
    bool improved = false;
    for (int h = 0; h < 8 && !improved; ++h, t *= 0.5) {
      std::array<double, 4> q = region;
      for (int k = 0; k < 4; ++k) q[size_t(k)] += t * delta[k];
      if (!(q[2] > 0 && q[3] > 0)) continue;
      const std::optional<Eigen::Vector4d> rq = BoxResidual(camera, wall, box, q);
      if (rq && rq->norm() < r->norm()) region = q, r = rq, improved = true;
    }
    if (!improved) break;
  }
  return region;
}

}  // namespace

std::optional<TagWall> FitWall(const CameraModel& camera, const std::array<Eigen::Vector2d, 4>& corners) {
  const std::array<Eigen::Vector2d, 4> c = SortCorners(camera, corners);
  const std::optional<Eigen::Vector3d> centre = CentreRay(camera, c);
  if (!centre) return std::nullopt;
  TagWall wall;
  wall.centre = *centre;
  // Start: the side from the angle between the top and bottom edges' midpoints; the wall
  // across the line of sight, then turned by up to ±83 degrees.
  const double side0 = AngleBetween(camera.Unproject(0.5 * (c[0] + c[1])), camera.Unproject(0.5 * (c[2] + c[3])));
  if (!(side0 > 0)) return std::nullopt;
  const double facing = std::atan2(-wall.centre.x(), wall.centre.z());
  double best_e = HUGE_VAL, angle = facing, side = side0;
  for (int i = 0; i <= 58; ++i)
    for (double f : {0.8, 0.9, 1.0, 1.1, 1.25}) {
      const double a = facing - 1.45 + i * (2.9 / 58);
      const double e = CornerError(camera, wall.centre, a, side0 * f, c);
      if (e < best_e) best_e = e, angle = a, side = side0 * f;
    }
  if (!std::isfinite(best_e)) return std::nullopt;
  // Refine by a pattern search on (angle, side).
  double step_a = 0.05, step_s = 0.05 * side;
  for (int it = 0; it < 60 && step_a > 1e-5; ++it) {
    bool improved = false;
    for (const auto& [da, ds] : {std::pair{step_a, 0.0}, {-step_a, 0.0}, {0.0, step_s}, {0.0, -step_s}}) {
      const double e = CornerError(camera, wall.centre, angle + da, side + ds, c);
      if (e < best_e && side + ds > 0) best_e = e, angle += da, side += ds, improved = true;
    }
    if (!improved) step_a *= 0.5, step_s *= 0.5;
  }
  wall.along = Along(angle);
  wall.side = side;
  wall.rms_px = std::sqrt(best_e / 4);
  return wall;
}

std::optional<Box> WallRegionBox(const CameraModel& camera, const TagWall& wall, double u, double v, double w,
                                 double h) {
  constexpr int kPerEdge = 8;
  const double us[4] = {u - w / 2, u + w / 2, u + w / 2, u - w / 2}, vs[4] = {v - h / 2, v - h / 2, v + h / 2, v + h / 2};
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL, ref = 0;
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < kPerEdge; ++i) {
      const double t = double(i) / kPerEdge;
      const double pu = us[k] + t * (us[(k + 1) % 4] - us[k]), pv = vs[k] + t * (vs[(k + 1) % 4] - vs[k]);
      Eigen::Vector2d p;
      if (!camera.Project(wall.centre + wall.side * (pu * wall.along + pv * kDown), &p)) return std::nullopt;
      if (k == 0 && i == 0) ref = p.x();
      const double x = Unwrap(camera, p.x(), ref);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
  // An outline around (or through) the camera has no meaningful box.
  if (IsPanorama(camera) && x1 - x0 > 0.5 * camera.width) return std::nullopt;
  Box box{x0, y0, x1 - x0, y1 - y0};
  if (IsPanorama(camera)) box.x -= camera.width * std::floor(box.x / camera.width);
  return box;
}

std::optional<std::array<double, 4>> WallRegionOfBox(const CameraModel& camera, const TagWall& wall, const Box& box) {
  const Eigen::Vector3d normal = wall.along.cross(kDown);
  const Eigen::Vector2d mids[4] = {{box.x, box.CenterY()}, {box.x + box.w, box.CenterY()}, {box.CenterX(), box.y},
                                   {box.CenterX(), box.y + box.h}};
  double u[4], v[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d ray = camera.Unproject(mids[k]);
    const double den = ray.dot(normal);
    if (std::abs(den) < 1e-12) return std::nullopt;
    const double lambda = wall.centre.dot(normal) / den;
    if (!(lambda > 0)) return std::nullopt;
    const Eigen::Vector3d d = lambda * ray - wall.centre;
    u[k] = d.dot(wall.along) / wall.side;
    v[k] = d.dot(kDown) / wall.side;
  }
  std::array<double, 4> region = {0.5 * (u[0] + u[1]), 0.5 * (v[2] + v[3]), u[1] - u[0], v[3] - v[2]};
  if (!(region[2] > 0 && region[3] > 0)) return std::nullopt;
  return MatchBox(camera, wall, box, region);
}

}  // namespace slowmark
