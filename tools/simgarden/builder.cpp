#include "tools/simgarden/builder.h"

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace slowmark::sim {
namespace {
using Color = Eigen::Vector3f;

// Renders tag36h11 `id` with libapriltag's own bit patterns, 8 px per cell, plus a mip chain.
TagTexture MakeTagTexture(int id) {
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family(tag36h11_create(),
                                                                          tag36h11_destroy);
  if (id < 0 || uint32_t(id) >= family->ncodes)
    throw Error("tag36h11 has no id " + std::to_string(id));
  image_u8_t* im = apriltag_to_image(family.get(), id);
  cv::Mat cells(im->height, im->width, CV_32F);
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) cells.at<float>(y, x) = im->buf[y * im->stride + x] / 255.0f;
  image_u8_destroy(im);
  TagTexture tex;
  tex.cells = cells.cols;
  cv::Mat level;
  cv::resize(cells, level, cv::Size(), 8, 8, cv::INTER_NEAREST);
  tex.levels.push_back(level);
  while (tex.levels.back().cols > 10) {
    cv::Mat next;
    cv::resize(tex.levels.back(), next, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    tex.levels.push_back(next);
  }
  return tex;
}
}  // namespace

Mat3 YawRotation(double yaw) { return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(); }

Mat3 FrameOf(const Vec3& right, const Vec3& up, const Vec3& normal) {
  Mat3 r;
  r.col(0) = right.normalized();
  r.col(1) = up.normalized();
  r.col(2) = normal.normalized();
  // A left-handed frame would mirror textures (a mirrored AprilTag does not decode).
  SLOWMARK_CHECK(r.determinant() > 0.99) << "right x up must equal the normal";
  return r;
}

Vec3 Facade::At(double s, double z, double out) const {
  return origin + right * s + Vec3::UnitZ() * z + normal * out;
}

int SceneBuilder::Surf(Material m, Color a, Color b, float scale) {
  Surface s;
  s.material = m;
  s.color_a = a;
  s.color_b = b;
  s.scale = scale;
  s.seed = uint32_t(scene_->surfaces.size() * 7919 + 13);
  return scene_->AddSurface(s);
}

int SceneBuilder::Box(const Vec3& base, const Vec3& size, double yaw, int surface, int surface_top,
                      bool obstacle) {
  Primitive p;
  p.shape = Shape::kBox;
  p.surface = surface;
  p.surface_top = surface_top;
  p.rot = YawRotation(yaw);
  p.half = 0.5 * size;
  p.center = base + Vec3(0, 0, 0.5 * size.z());
  if (obstacle) ObstacleRect(base.head<2>(), 0.5 * size.head<2>(), yaw);
  return scene_->AddPrimitive(p);
}

Facade SceneBuilder::FaceOf(const Vec3& base, const Vec3& size, double yaw, Side side) const {
  const Mat3 r = YawRotation(yaw);
  const Vec3 x = r.col(0), y = r.col(1);
  const double hx = 0.5 * size.x(), hy = 0.5 * size.y();
  Facade f;
  f.height = size.z();
  switch (side) {
    case Side::kFront: f.normal = -y; f.right = x; f.origin = base - y * hy - x * hx; f.length = size.x(); break;
    case Side::kBack: f.normal = y; f.right = -x; f.origin = base + y * hy + x * hx; f.length = size.x(); break;
    case Side::kLeft: f.normal = -x; f.right = -y; f.origin = base - x * hx + y * hy; f.length = size.y(); break;
    case Side::kRight: f.normal = x; f.right = y; f.origin = base + x * hx - y * hy; f.length = size.y(); break;
  }
  f.origin.z() = base.z();
  return f;
}

int SceneBuilder::OnFacade(const Facade& f, double s, double z, double w, double h, int surface,
                           double out) {
  Primitive p;
  p.shape = Shape::kQuad;
  p.surface = surface;
  p.center = f.At(s + 0.5 * w, z + 0.5 * h, out);
  p.rot = FrameOf(f.right, Vec3::UnitZ(), f.normal);
  p.half = Vec3(0.5 * w, 0.5 * h, 0);
  p.casts_shadow = false;  // flush with the wall
  return scene_->AddPrimitive(p);
}

Facade SceneBuilder::House(const Vec2& c, const Vec3& size, double yaw, Side garden_side) {
  const int brick = Surf(Material::kBrick, {0.36f, 0.13f, 0.08f}, {0.55f, 0.52f, 0.47f}, 1.0f);
  const int roof = Surf(Material::kRoof, {0.12f, 0.12f, 0.14f}, {0.08f, 0.08f, 0.09f}, 1.0f);
  const Vec3 base(c.x(), c.y(), 0);
  Box(base, size, yaw, brick, roof, true);
  // Roof slab with an overhang and a plinth course along the bottom.
  Box(base + Vec3(0, 0, size.z()), Vec3(size.x() + 0.6, size.y() + 0.6, 0.25), yaw, roof);
  const int plinth = Surf(Material::kPlaster, {0.30f, 0.30f, 0.30f}, {0.25f, 0.25f, 0.25f}, 0.5f);
  Box(base, Vec3(size.x() + 0.06, size.y() + 0.06, 0.35), yaw, plinth);
  Box(base + Vec3(0.25 * size.x(), 0.1 * size.y(), size.z() + 0.25), Vec3(0.5, 0.5, 1.0), yaw, brick);
  return FaceOf(base, size, yaw, garden_side);
}

Facade SceneBuilder::Shed(const Vec2& c, const Vec3& size, double yaw, Side garden_side) {
  const int wood = Surf(Material::kWood, {0.30f, 0.19f, 0.10f}, {0.20f, 0.12f, 0.06f}, 0.12f);
  const int roof = Surf(Material::kRoof, {0.10f, 0.16f, 0.10f}, {0.06f, 0.09f, 0.06f}, 0.5f);
  const Vec3 base(c.x(), c.y(), 0);
  Box(base, size, yaw, wood, roof, true);
  // A single-pitch roof slab, tilted about the shed's x axis.
  Primitive p;
  p.shape = Shape::kBox;
  p.surface = roof;
  p.rot = YawRotation(yaw) * Eigen::AngleAxisd(0.12, Vec3::UnitX()).toRotationMatrix();
  p.half = Vec3(0.5 * size.x() + 0.25, 0.5 * size.y() + 0.3, 0.05);
  p.center = base + Vec3(0, 0, size.z() + 0.12);
  scene_->AddPrimitive(p);
  return FaceOf(base, size, yaw, garden_side);
}

void SceneBuilder::CylinderPrim(const Vec3& base, const Vec3& axis, double radius, double length,
                                int surface, bool shadow) {
  Primitive p;
  p.shape = Shape::kCylinder;
  p.surface = surface;
  p.center = base;
  const Vec3 z = axis.normalized();
  const Vec3 x = (std::abs(z.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX()).cross(z).normalized();
  p.rot = FrameOf(x, z.cross(x), z);
  p.half = Vec3(radius, radius, length);
  p.casts_shadow = shadow;
  scene_->AddPrimitive(p);
}

void SceneBuilder::EllipsoidPrim(const Vec3& center, const Vec3& radii, int surface) {
  Primitive p;
  p.shape = Shape::kEllipsoid;
  p.surface = surface;
  p.center = center;
  p.half = radii;
  scene_->AddPrimitive(p);
}

void SceneBuilder::ObstacleRect(const Vec2& center, const Vec2& half, double yaw) {
  Footprint f;
  f.center = center;
  f.half = half;
  f.yaw = yaw;
  scene_->obstacles.push_back(f);
}

void SceneBuilder::ObstacleCircle(const Vec2& center, double radius) {
  Footprint f;
  f.center = center;
  f.radius = radius;
  scene_->obstacles.push_back(f);
}

void SceneBuilder::Tree(const Vec2& at, double height, double crown_radius, uint32_t variant) {
  const int bark = Surf(Material::kBark, {0.16f, 0.11f, 0.07f}, {0.09f, 0.06f, 0.04f}, 0.3f);
  const float g = 0.16f + 0.05f * float(variant % 3);
  const int leaves = Surf(Material::kLeaves, {0.06f, g, 0.04f}, {0.03f, 0.08f, 0.02f}, 0.25f);
  const double trunk_r = 0.08 + 0.03 * crown_radius;
  CylinderPrim(Vec3(at.x(), at.y(), 0), Vec3::UnitZ(), trunk_r, height - crown_radius, bark);
  const Vec3 crown(at.x(), at.y(), height - 0.9 * crown_radius);
  EllipsoidPrim(crown, Vec3(crown_radius, crown_radius * 0.95, crown_radius * 1.05), leaves);
  const double side = 0.55 * crown_radius;
  const double a = 2.1 * variant;
  EllipsoidPrim(crown + Vec3(side * std::cos(a), side * std::sin(a), -0.35 * crown_radius),
                Vec3(0.6, 0.6, 0.5) * crown_radius, leaves);
  ObstacleCircle(at, trunk_r + 0.05);
}

void SceneBuilder::Bush(const Vec2& at, double rx, double ry, double rz, uint32_t variant) {
  const float g = 0.13f + 0.04f * float(variant % 4);
  const int leaves = Surf(Material::kLeaves, {0.05f + 0.02f * float(variant % 2), g, 0.04f},
                          {0.02f, 0.07f, 0.02f}, 0.12f);
  EllipsoidPrim(Vec3(at.x(), at.y(), 0.7 * rz), Vec3(rx, ry, rz), leaves);
  ObstacleCircle(at, std::max(rx, ry));
}

void SceneBuilder::Hedge(const Vec2& a, const Vec2& b, double height, double thickness) {
  const int hedge = Surf(Material::kHedge, {0.05f, 0.14f, 0.04f}, {0.02f, 0.06f, 0.02f}, 0.1f);
  const Vec2 d = b - a;
  const double yaw = std::atan2(d.y(), d.x());
  const Vec2 m = 0.5 * (a + b);
  Box(Vec3(m.x(), m.y(), 0), Vec3(d.norm() + thickness, thickness, height), yaw, hedge, -1, false);
}

Facade SceneBuilder::Fence(const Vec2& a, const Vec2& b, double height) {
  const int planks = Surf(Material::kWood, {0.36f, 0.25f, 0.15f}, {0.22f, 0.15f, 0.09f}, 0.15f);
  const int post = Surf(Material::kWood, {0.20f, 0.14f, 0.08f}, {0.15f, 0.10f, 0.06f}, 0.1f);
  const Vec2 d = b - a;
  const double len = d.norm(), yaw = std::atan2(d.y(), d.x());
  const Vec2 m = 0.5 * (a + b);
  Box(Vec3(m.x(), m.y(), 0), Vec3(len, 0.03, height), yaw, planks);
  const int posts = std::max(1, int(std::round(len / 2.0)));
  for (int i = 0; i <= posts; ++i) {
    const Vec2 p = a + d * (double(i) / posts);
    Box(Vec3(p.x(), p.y(), 0), Vec3(0.09, 0.09, height + 0.08), yaw, post);
  }
  // Seen from the front, a is on the left and b on the right: the facade faces the right of a->b.
  Facade f;
  f.right = Vec3(d.x(), d.y(), 0) / len;
  f.normal = Vec3(f.right.y(), -f.right.x(), 0);
  f.origin = Vec3(a.x(), a.y(), 0) + f.normal * 0.015;
  f.length = len;
  f.height = height;
  return f;
}

Facade SceneBuilder::Wall(const Vec2& a, const Vec2& b, double height) {
  const int brick = Surf(Material::kBrick, {0.42f, 0.30f, 0.20f}, {0.50f, 0.48f, 0.44f}, 0.9f);
  const Vec2 d = b - a;
  const double len = d.norm(), yaw = std::atan2(d.y(), d.x());
  const Vec2 m = 0.5 * (a + b);
  Box(Vec3(m.x(), m.y(), 0), Vec3(len, 0.24, height), yaw, brick);
  Facade f;  // as Fence(): a on the left seen from the front
  f.right = Vec3(d.x(), d.y(), 0) / len;
  f.normal = Vec3(f.right.y(), -f.right.x(), 0);
  f.origin = Vec3(a.x(), a.y(), 0) + f.normal * 0.12;
  f.length = len;
  f.height = height;
  return f;
}

void SceneBuilder::FlowerBed(const Vec2& c, const Vec2& size, double yaw, uint32_t variant) {
  const int edge = Surf(Material::kWood, {0.25f, 0.17f, 0.10f}, {0.18f, 0.12f, 0.07f}, 0.2f);
  Surface soil;
  soil.material = Material::kSoil;
  soil.color_a = {0.12f, 0.07f, 0.04f};
  const Color palette[4] = {{0.7f, 0.1f, 0.1f}, {0.8f, 0.7f, 0.1f}, {0.5f, 0.2f, 0.6f}, {0.8f, 0.8f, 0.8f}};
  soil.color_b = palette[variant % 4];
  soil.scale = 0.08f;
  soil.seed = 977u + variant;
  const int top = scene_->AddSurface(soil);
  Box(Vec3(c.x(), c.y(), 0), Vec3(size.x(), size.y(), 0.15), yaw, edge, top, true);
  const int plants = Surf(Material::kLeaves, {0.07f, 0.20f, 0.05f}, palette[(variant + 1) % 4], 0.05f);
  const Mat3 r = YawRotation(yaw);
  for (int i = 0; i < 3; ++i) {
    const Vec3 off = r * Vec3((i - 1) * 0.3 * size.x(), 0, 0);
    EllipsoidPrim(Vec3(c.x(), c.y(), 0.2) + off, Vec3(0.18 * size.x(), 0.35 * size.y(), 0.25), plants);
  }
}

void SceneBuilder::Patio(const Vec2& c, const Vec2& size, double yaw) {
  const int tiles = Surf(Material::kPatio, {0.45f, 0.42f, 0.38f}, {0.25f, 0.24f, 0.22f}, 0.6f);
  Box(Vec3(c.x(), c.y(), 0), Vec3(size.x(), size.y(), 0.03), yaw, tiles, -1, true);
  scene_->obstacles.back().low = true;
}

void SceneBuilder::Table(const Vec2& at, double yaw) {
  const int top = Surf(Material::kWood, {0.45f, 0.30f, 0.16f}, {0.30f, 0.20f, 0.10f}, 0.1f);
  const int metal = Surf(Material::kPaint, {0.05f, 0.05f, 0.05f});
  Box(Vec3(at.x(), at.y(), 0.70), Vec3(1.4, 0.8, 0.04), yaw, top);
  const Mat3 r = YawRotation(yaw);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Vec3 leg = Vec3(at.x(), at.y(), 0) + r * Vec3(sx * 0.62, sy * 0.32, 0);
      CylinderPrim(leg, Vec3::UnitZ(), 0.025, 0.70, metal);
    }
  ObstacleRect(at, Vec2(0.75, 0.45), yaw);
}

void SceneBuilder::Chair(const Vec2& at, double yaw) {
  const int plastic = Surf(Material::kPlastic, {0.75f, 0.75f, 0.72f}, {0.6f, 0.6f, 0.6f});
  const Mat3 r = YawRotation(yaw);
  Box(Vec3(at.x(), at.y(), 0.42), Vec3(0.45, 0.45, 0.04), yaw, plastic);
  const Vec3 back = Vec3(at.x(), at.y(), 0.42) + r * Vec3(-0.21, 0, 0);
  Box(back, Vec3(0.04, 0.45, 0.45), yaw, plastic);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      CylinderPrim(Vec3(at.x(), at.y(), 0) + r * Vec3(sx * 0.2, sy * 0.2, 0), Vec3::UnitZ(), 0.02,
                   0.42, plastic);
  ObstacleRect(at, Vec2(0.3, 0.3), yaw);
}

void SceneBuilder::Umbrella(const Vec2& at, double radius) {
  const int pole = Surf(Material::kPaint, {0.6f, 0.6f, 0.6f});
  const int fabric = Surf(Material::kFabric, {0.65f, 0.08f, 0.06f}, {0.75f, 0.72f, 0.65f}, 0.0f);
  CylinderPrim(Vec3(at.x(), at.y(), 0), Vec3::UnitZ(), 0.025, 2.35, pole);
  Primitive p;
  p.shape = Shape::kCone;
  p.surface = fabric;
  p.center = Vec3(at.x(), at.y(), 2.45);
  p.half = Vec3(radius, radius, 0.55);
  scene_->AddPrimitive(p);
  ObstacleCircle(at, 0.15);
}

void SceneBuilder::Car(const Vec2& at, double yaw, const Color& paint) {
  const int body = Surf(Material::kPaint, paint, paint * 0.6f);
  const int glass = Surf(Material::kCarGlass, {0.03f, 0.04f, 0.05f}, paint);
  const int tyre = Surf(Material::kTyre, {0.03f, 0.03f, 0.03f}, {0.4f, 0.4f, 0.42f});
  const Mat3 r = YawRotation(yaw);
  const Vec3 base(at.x(), at.y(), 0);
  Box(base + Vec3(0, 0, 0.3), Vec3(4.3, 1.8, 0.75), yaw, body);
  Box(base + r * Vec3(-0.3, 0, 0) + Vec3(0, 0, 1.05), Vec3(2.3, 1.6, 0.5), yaw, glass, body);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Vec3 c = base + r * Vec3(sx * 1.35, sy * 0.92, 0.32) - r.col(1) * (sy * 0.1);
      CylinderPrim(c, r.col(1) * sy, 0.32, 0.2, tyre);
    }
  ObstacleRect(at, Vec2(2.2, 0.95), yaw);
}

void SceneBuilder::Bicycle(const Vec2& at, double yaw) {
  const int tyre = Surf(Material::kTyre, {0.03f, 0.03f, 0.03f}, {0.5f, 0.5f, 0.5f});
  const int frame = Surf(Material::kPaint, {0.05f, 0.20f, 0.55f});
  const Mat3 r = YawRotation(yaw);
  const Vec3 base(at.x(), at.y(), 0);
  const Vec3 fwd = r.col(0), side = r.col(1);
  for (int s : {-1, 1}) {
    Primitive w;
    w.shape = Shape::kDisk;
    w.surface = tyre;
    w.center = base + fwd * (0.52 * s) + Vec3(0, 0, 0.34);
    w.rot = FrameOf(fwd, Vec3::UnitZ(), -side);
    w.half = Vec3(0.34, 0.29, 0);
    scene_->AddPrimitive(w);
  }
  const Vec3 rear = base - fwd * 0.52 + Vec3(0, 0, 0.34), front = base + fwd * 0.52 + Vec3(0, 0, 0.34);
  const Vec3 seat = base - fwd * 0.15 + Vec3(0, 0, 0.85), head = base + fwd * 0.42 + Vec3(0, 0, 0.9);
  const Vec3 crank = base + Vec3(0, 0, 0.32);
  auto tube = [&](const Vec3& a, const Vec3& b) { CylinderPrim(a, b - a, 0.018, (b - a).norm(), frame); };
  tube(rear, seat);
  tube(rear, crank);
  tube(crank, seat);
  tube(crank, head);
  tube(seat, head);
  tube(head, front);
  Box(seat + Vec3(0, 0, 0.02), Vec3(0.25, 0.1, 0.05), yaw, tyre);
  CylinderPrim(head + Vec3(0, 0, 0.12) - side * 0.25, side, 0.015, 0.5, tyre);
  ObstacleRect(at, Vec2(0.9, 0.3), yaw);
}

void SceneBuilder::Ball(const Vec2& at, double radius) {
  const int s = Surf(Material::kPlastic, {0.8f, 0.5f, 0.05f}, {0.9f, 0.9f, 0.9f});
  EllipsoidPrim(Vec3(at.x(), at.y(), radius), Vec3(radius, radius, radius), s);
}

void SceneBuilder::TagBoard(const Facade& f, int id, double s, double z, double paper_w,
                            double paper_h, const std::string& surface_name) {
  sim::TagBoard board;
  board.id = id;
  board.paper_width = paper_w;
  board.paper_height = paper_h;
  board.tag_size = 0.8 * paper_w;  // 8 of the 10 cells: the white border is the paper margin
  board.right = f.right;
  board.up = Vec3::UnitZ();
  board.normal = f.normal;
  board.surface_name = surface_name;
  // The tag sits in the upper part of a portrait sheet, as printed.
  const double tag_total = paper_w;  // 10 cells across
  board.center = f.At(s + 0.5 * paper_w, z + paper_h - 0.5 * tag_total, 0.006);
  Surface paper;
  paper.material = Material::kTag;
  paper.color_a = {0.80f, 0.80f, 0.78f};
  paper.color_b = {0.03f, 0.03f, 0.03f};
  paper.tag_index = int(scene_->tags.size());
  const int surface = scene_->AddSurface(paper);
  Primitive p;
  p.shape = Shape::kQuad;
  p.surface = surface;
  p.center = f.At(s + 0.5 * paper_w, z + 0.5 * paper_h, 0.006);
  p.rot = FrameOf(f.right, Vec3::UnitZ(), f.normal);
  p.half = Vec3(0.5 * paper_w, 0.5 * paper_h, 0);
  p.casts_shadow = false;
  scene_->AddPrimitive(p);
  scene_->tags.push_back(board);
  scene_->tag_textures.push_back(MakeTagTexture(id));
}

void SceneBuilder::Landmark(const Facade& f, int id, int tag_id, const std::string& name, double s,
                            double z, double w, double h) {
  LandmarkRegion r;
  r.id = id;
  r.tag_id = tag_id;
  r.name = name;
  r.right = f.right;
  r.up = Vec3::UnitZ();
  r.normal = f.normal;
  r.width = w;
  r.height = h;
  r.center = f.At(s + 0.5 * w, z + 0.5 * h, 0.005);
  scene_->landmarks.push_back(r);
}

}  // namespace slowmark::sim
