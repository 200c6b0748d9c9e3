// The garden scene: textured primitives, AprilTag boards, landmark regions, zones, the
// mowable lawn and its obstacles. The renderer (renderer.h) ray-casts it.
//
// Frames and units: world x east, y north, z up, metres. Every primitive stores
// local-to-world rotation `rot` (columns are the local axes) and a centre; intersection
// transforms the ray into the local frame. Scenes are built by code (scenes.cpp) and are
// identical for every seed; the seed only moves dynamic objects and furniture (--dynamic).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace slowmark::sim {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Mat3 = Eigen::Matrix3d;

// Material kinds; evaluated by a switch in shading.cpp (no per-pixel virtual calls).
enum class Material : uint8_t {
  kLawn, kPatio, kGravel, kSoil, kBrick, kPlaster, kRoof, kWindow, kDoor, kWood, kHedge,
  kLeaves, kBark, kPaint, kCarGlass, kFabric, kPlastic, kTyre, kTag, kSkin, kCloth, kBackdrop
};

struct Surface {
  Material material = Material::kPaint;
  Eigen::Vector3f color_a{0.5f, 0.5f, 0.5f};  // linear RGB albedo, main colour
  Eigen::Vector3f color_b{0.3f, 0.3f, 0.3f};  // secondary colour (stripes, mortar, frame)
  float scale = 1.0f;                          // pattern size, m (bricks, planks, stripes)
  int tag_index = -1;                          // kTag: index into Scene::tags
  uint32_t seed = 1;                           // noise seed
};

enum class Shape : uint8_t { kBox, kCylinder, kEllipsoid, kQuad, kDisk, kCone };

// Local shapes: kBox [-half, half]^3; kCylinder axis z in [0, half.z], radius half.x;
// kEllipsoid radii half; kQuad plane z = 0, |x| <= half.x, |y| <= half.y (x = right,
// y = up on the surface, z = normal); kDisk plane z = 0, half.y <= r <= half.x;
// kCone apex at the origin opening towards -z down to z = -half.z with radius half.x.
struct Primitive {
  Shape shape = Shape::kBox;
  int surface = 0;       // index into Scene::surfaces
  int surface_top = -1;  // kBox: surface of the +z face (roofs, table tops); -1 = same
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Ones();
  Mat3 rot = Mat3::Identity();
  bool casts_shadow = true;
  // Bounding sphere, filled by Finalize().
  Vec3 bound_center = Vec3::Zero();
  double bound_radius = 0;
  void Finalize();
};

// An AprilTag board: white paper with the tag (black border edge `tag_size`) centred on it.
struct TagBoard {
  int id = 0;                         // tag36h11 id
  Vec3 center = Vec3::Zero();         // paper centre, world
  Vec3 right = Vec3::UnitX(), up = Vec3::UnitZ(), normal = -Vec3::UnitY();
  double tag_size = 0.3;              // m, outer edge of the black border
  double paper_width = 0.297, paper_height = 0.42;  // m (A3 portrait by default)
  std::string surface_name;           // what it hangs on, for docs and the preview
  // The 4 outer corners of the black border, world, counter-clockwise seen from the front
  // starting bottom-left (libapriltag's order in image coordinates with y down).
  std::vector<Vec3> BorderCorners() const;
};

// A landmark region on the same surface as its tag (the truth for landmark learning).
struct LandmarkRegion {
  int id = 0;
  int tag_id = 0;
  std::string name;                   // e.g. "shed window"
  Vec3 center = Vec3::Zero();
  Vec3 right = Vec3::UnitX(), up = Vec3::UnitZ(), normal = -Vec3::UnitY();
  double width = 1.0, height = 1.0;   // m
  std::vector<Vec3> Corners() const;  // bottom-left, bottom-right, top-right, top-left
};

struct Zone {
  std::string name;
  std::vector<Vec2> polygon;  // world x, y
};

// A 2D footprint the mower cannot enter: a circle, or an oriented rectangle.
struct Footprint {
  Vec2 center = Vec2::Zero();
  double radius = 0;          // > 0: circle
  Vec2 half = Vec2::Zero();   // rectangle half sizes (used when radius == 0)
  double yaw = 0;             // rectangle orientation, rad
  bool low = false;           // flat (a patio): the mower avoids it, a camera may stand on it
  bool Contains(const Vec2& p, double margin) const;
};

// A person walking back and forth along a polyline (--dynamic).
struct Walker {
  std::vector<Vec2> path;
  double speed = 1.0;  // m/s
  double phase = 0;    // s
  int shirt_surface = 0, trousers_surface = 0, skin_surface = 0;
  Vec2 PositionAt(double t, double* heading) const;
};

// Tag images with a mip chain (level 0: 8 px per cell).
struct TagTexture {
  std::vector<cv::Mat> levels;  // CV_32F, 1 = white
  int cells = 10;               // total width in cells incl. the white border
};

struct Scene {
  std::string name;
  std::vector<Surface> surfaces;
  std::vector<Primitive> primitives;
  std::vector<TagBoard> tags;
  std::vector<TagTexture> tag_textures;   // parallel to tags
  std::vector<LandmarkRegion> landmarks;
  std::vector<Zone> zones;
  std::vector<Vec2> lawn;                 // mowable polygon, counter-clockwise
  std::vector<Footprint> obstacles;
  std::vector<Walker> walkers;
  Vec2 backdrop_center = Vec2::Zero();    // distant tree line / houses ring
  double backdrop_radius = 60;            // m
  Vec2 extent_min = Vec2::Zero(), extent_max = Vec2::Zero();  // map bounds, m

  int AddSurface(const Surface& s);
  int AddPrimitive(Primitive p);          // finalizes bounds; returns index
  double LawnArea() const;                // m^2
  bool InLawn(const Vec2& p) const;
  // Inside the lawn, at least `margin` m from its edge and from every obstacle (low ones
  // such as the patio are ignored when allow_low is true: test grids cover them).
  bool IsFree(const Vec2& p, double margin, bool allow_low = false) const;
  std::string ZoneAt(const Vec2& p) const;  // "" when outside every zone
};

struct SceneOptions {
  std::string name = "sim18";  // small | sim18 | big
  bool anchors = true;          // place the AprilTag boards
  bool dynamic = false;         // people walking, furniture moved
  uint64_t random_seed = 1;     // moves furniture and people when dynamic
  void Check() const;
};

Scene BuildScene(const SceneOptions& options);
const std::vector<std::string>& SceneNames();

bool PointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p);
double PolygonArea(const std::vector<Vec2>& polygon);
double DistanceToPolygonEdge(const std::vector<Vec2>& polygon, const Vec2& p);

}  // namespace slowmark::sim
