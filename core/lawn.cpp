#include "core/lawn.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace slowmark {

bool LawnObstacle::Contains(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - center;
  if (radius > 0) return d.norm() < radius;
  const double c = std::cos(yaw), s = std::sin(yaw);
  return std::abs(c * d.x() + s * d.y()) < half.x() && std::abs(-s * d.x() + c * d.y()) < half.y();
}

bool PointInPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

bool Lawn::Drivable(const Eigen::Vector2d& p) const {
  if (polygon.size() < 3 || !PointInPolygon(polygon, p)) return false;
  for (const LawnObstacle& o : obstacles)
    if (o.Contains(p)) return false;
  return true;
}

double Lawn::PolygonArea() const {
  double a = 0;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
    a += polygon[j].x() * polygon[i].y() - polygon[i].x() * polygon[j].y();
  return std::abs(a) / 2;
}

Eigen::Vector2d Lawn::Min() const {
  Eigen::Vector2d m = polygon.empty() ? Eigen::Vector2d::Zero() : polygon.front();
  for (const auto& p : polygon) m = m.cwiseMin(p);
  return m;
}

Eigen::Vector2d Lawn::Max() const {
  Eigen::Vector2d m = polygon.empty() ? Eigen::Vector2d::Zero() : polygon.front();
  for (const auto& p : polygon) m = m.cwiseMax(p);
  return m;
}

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

namespace {

Eigen::Vector2d Point(const nlohmann::json& v, const std::string& file, const std::string& field) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
    throw Error(file + ": field '" + field + "': expected [x, y] in metres");
  return {v[0].get<double>(), v[1].get<double>()};
}

double Number(const nlohmann::json& o, const char* key, const std::string& file, const std::string& field) {
  if (!o.contains(key)) return 0;
  const auto& v = o[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
    throw Error(file + ": field '" + field + "." + key + "': expected a finite number >= 0");
  return v.get<double>();
}

Lawn LawnFromScene(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file + ": not valid JSON (" + e.what() + ")");
  }
  Lawn lawn;
  lawn.source = "scene.json";
  if (!j.contains("lawn") || !j["lawn"].is_array() || j["lawn"].size() < 3)
    throw Error(file + ": field 'lawn': expected a polygon of at least 3 [x, y] points");
  for (size_t i = 0; i < j["lawn"].size(); ++i) lawn.polygon.push_back(Point(j["lawn"][i], file, "lawn[" + std::to_string(i) + "]"));
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array()) throw Error(file + ": field 'obstacles': expected an array");
    for (size_t i = 0; i < j["obstacles"].size(); ++i) {
      const auto& o = j["obstacles"][i];
      const std::string field = "obstacles[" + std::to_string(i) + "]";
      if (!o.is_object() || !o.contains("center")) throw Error(file + ": field '" + field + "': expected {center, radius | half, yaw}");
      LawnObstacle ob;
      ob.center = Point(o["center"], file, field + ".center");
      ob.radius = Number(o, "radius", file, field);
      if (o.contains("half")) ob.half = Point(o["half"], file, field + ".half");
      if (o.contains("yaw")) {
        if (!o["yaw"].is_number()) throw Error(file + ": field '" + field + ".yaw': expected radians");
        ob.yaw = o["yaw"].get<double>();
      }
      if (ob.radius <= 0 && !(ob.half.x() > 0 && ob.half.y() > 0))
        throw Error(file + ": field '" + field + "': needs a radius > 0 or half sizes > 0");
      lawn.obstacles.push_back(ob);
    }
  }
  return lawn;
}

}  // namespace

Lawn ReadLawn(const Recording& rec) {
  const std::filesystem::path scene = rec.dir / "scene.json";
  if (std::filesystem::exists(scene)) return LawnFromScene(scene);
  std::vector<Eigen::Vector2d> pts;
  for (const FrameRecord& f : rec.frames)
    if (f.truth) pts.emplace_back(f.truth->x, f.truth->y);
  Lawn lawn;
  lawn.source = "convex hull of the truth positions";
  if (pts.empty())
    throw Error((rec.dir / "frames.csv").string() +
                ": the lawn is the convex hull of the truth positions (no scene.json), but no frame has a truth pose");
  lawn.polygon = ConvexHull(pts);
  if (lawn.polygon.size() < 3 || lawn.PolygonArea() < 1e-6) {  // on one line: the box around them, 0.5 m wider
    Eigen::Vector2d lo = pts.front(), hi = pts.front();
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    lo.array() -= 0.5;
    hi.array() += 0.5;
    lawn.polygon = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
    lawn.source = "box around the truth positions (they lie on one line)";
  }
  return lawn;
}

}  // namespace slowmark
