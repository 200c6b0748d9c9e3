#include "tools/simgarden/scene.h"

#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace slowmark::sim {

void Primitive::Finalize() {
  bound_center = center;
  switch (shape) {
    case Shape::kBox: bound_radius = half.norm(); break;
    case Shape::kCylinder:
      bound_center = center + rot.col(2) * (0.5 * half.z());
      bound_radius = std::hypot(half.x(), 0.5 * half.z());
      break;
    case Shape::kEllipsoid: bound_radius = half.maxCoeff(); break;
    case Shape::kQuad: bound_radius = std::hypot(half.x(), half.y()); break;
    case Shape::kDisk: bound_radius = half.x(); break;
    case Shape::kCone:
      bound_center = center - rot.col(2) * (0.5 * half.z());
      bound_radius = std::hypot(half.x(), 0.5 * half.z());
      break;
  }
  bound_radius += 1e-6;
}

std::vector<Vec3> TagBoard::BorderCorners() const {
  const double h = 0.5 * tag_size;
  // Seen from the front with image y down: bottom-left, bottom-right, top-right, top-left.
  return {center - h * right - h * up, center + h * right - h * up, center + h * right + h * up,
          center - h * right + h * up};
}

std::vector<Vec3> LandmarkRegion::Corners() const {
  const double w = 0.5 * width, h = 0.5 * height;
  return {center - w * right - h * up, center + w * right - h * up, center + w * right + h * up,
          center - w * right + h * up};
}

bool Footprint::Contains(const Vec2& p, double margin) const {
  const Vec2 d = p - center;
  if (radius > 0) return d.norm() < radius + margin;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
  return std::abs(lx) < half.x() + margin && std::abs(ly) < half.y() + margin;
}

Vec2 Walker::PositionAt(double t, double* heading) const {
  // Back and forth along the polyline at constant speed.
  double total = 0;
  for (size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  if (path.size() < 2 || total <= 0) {
    if (heading) *heading = 0;
    return path.empty() ? Vec2::Zero() : path[0];
  }
  double s = std::fmod((t + phase) * speed, 2 * total);
  if (s < 0) s += 2 * total;
  const bool back = s > total;
  if (back) s = 2 * total - s;
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec2 seg = path[i] - path[i - 1];
    const double len = seg.norm();
    if (s <= len || i + 1 == path.size()) {
      const Vec2 dir = seg / len;
      if (heading) *heading = std::atan2(back ? -dir.y() : dir.y(), back ? -dir.x() : dir.x());
      return path[i - 1] + dir * std::min(s, len);
    }
    s -= len;
  }
  return path.back();
}

int Scene::AddSurface(const Surface& s) {
  surfaces.push_back(s);
  return int(surfaces.size()) - 1;
}

int Scene::AddPrimitive(Primitive p) {
  p.Finalize();
  primitives.push_back(p);
  return int(primitives.size()) - 1;
}

bool PointInPolygon(const std::vector<Vec2>& poly, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double PolygonArea(const std::vector<Vec2>& poly) {
  double a = 0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    a += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  return 0.5 * std::abs(a);
}

double DistanceToPolygonEdge(const std::vector<Vec2>& poly, const Vec2& p) {
  double best = 1e300;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 ab = poly[i] - poly[j];
    const double t = std::clamp((p - poly[j]).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (poly[j] + t * ab - p).norm());
  }
  return best;
}

double Scene::LawnArea() const { return PolygonArea(lawn); }

bool Scene::InLawn(const Vec2& p) const { return PointInPolygon(lawn, p); }

bool Scene::IsFree(const Vec2& p, double margin, bool allow_low) const {
  if (!InLawn(p) || DistanceToPolygonEdge(lawn, p) < margin) return false;
  for (const Footprint& f : obstacles)
    if (!(allow_low && f.low) && f.Contains(p, margin)) return false;
  return true;
}

std::string Scene::ZoneAt(const Vec2& p) const {
  for (const Zone& z : zones)
    if (PointInPolygon(z.polygon, p)) return z.name;
  return "";
}

void SceneOptions::Check() const {
  const auto& names = SceneNames();
  CheckOption(std::find(names.begin(), names.end(), name) != names.end(), "SceneOptions", "name",
              "must be small, sim18 or big", name);
}

}  // namespace slowmark::sim
