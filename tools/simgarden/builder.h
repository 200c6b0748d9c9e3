// Composite garden objects built from primitives (houses, sheds, trees, fences, cars, ...).
//
// Each builder adds primitives, their 2D footprint (as an obstacle, where the mower cannot
// drive) and returns what later placement needs, e.g. a Facade to hang windows and tags on.
// Positions are world metres; yaw is radians counter-clockwise from world x.
#pragma once

#include <string>

#include "tools/simgarden/scene.h"

namespace slowmark::sim {

// A vertical wall face: `origin` is its bottom-left corner on the ground seen from the front,
// `right` runs along it, `normal` points out of the wall towards the viewer.
struct Facade {
  Vec3 origin = Vec3::Zero();
  Vec3 right = Vec3::UnitX();
  Vec3 normal = -Vec3::UnitY();
  double length = 1, height = 1;
  // The point `s` m along the face, `z` m up, `out` m in front of it.
  Vec3 At(double s, double z, double out = 0.0) const;
};

enum class Side { kFront, kBack, kLeft, kRight };  // -y, +y, -x, +x faces of a box

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene* scene) : scene_(scene) {}

  int Surf(Material m, Eigen::Vector3f a, Eigen::Vector3f b = {0.3f, 0.3f, 0.3f},
           float scale = 1.0f);

  // Boxes are given by the centre of their base (x, y, z0), size and yaw.
  int Box(const Vec3& base, const Vec3& size, double yaw, int surface, int surface_top = -1,
          bool obstacle = false);
  Facade FaceOf(const Vec3& base, const Vec3& size, double yaw, Side side) const;
  // A flat feature (window, door, sign) on a facade: s, z of its bottom-left corner, size.
  int OnFacade(const Facade& f, double s, double z, double w, double h, int surface,
               double out = 0.004);

  Facade House(const Vec2& center, const Vec3& size, double yaw, Side garden_side);
  Facade Shed(const Vec2& center, const Vec3& size, double yaw, Side garden_side);
  void Tree(const Vec2& at, double height, double crown_radius, uint32_t variant);
  void Bush(const Vec2& at, double rx, double ry, double rz, uint32_t variant);
  void Hedge(const Vec2& a, const Vec2& b, double height, double thickness);
  // Fences and walls run from a (left, seen from the front) to b (right): they face the right
  // of a->b, and facade positions s are measured from a.
  Facade Fence(const Vec2& a, const Vec2& b, double height);
  Facade Wall(const Vec2& a, const Vec2& b, double height);  // brick garden wall
  void FlowerBed(const Vec2& center, const Vec2& size, double yaw, uint32_t variant);
  void Patio(const Vec2& center, const Vec2& size, double yaw);
  void Table(const Vec2& at, double yaw);
  void Chair(const Vec2& at, double yaw);
  void Umbrella(const Vec2& at, double radius);
  void Car(const Vec2& at, double yaw, const Eigen::Vector3f& paint);
  void Bicycle(const Vec2& at, double yaw);
  void Ball(const Vec2& at, double radius);

  // An AprilTag board on a facade (paper_w x paper_h m), bottom-left of the paper at (s, z).
  void TagBoard(const Facade& f, int id, double s, double z, double paper_w, double paper_h,
                const std::string& surface_name);
  // A landmark region on a facade, bottom-left at (s, z).
  void Landmark(const Facade& f, int id, int tag_id, const std::string& name, double s, double z,
                double w, double h);

  void CylinderPrim(const Vec3& base, const Vec3& axis, double radius, double length, int surface,
                    bool shadow = true);
  void EllipsoidPrim(const Vec3& center, const Vec3& radii, int surface);
  void ObstacleRect(const Vec2& center, const Vec2& half, double yaw);
  void ObstacleCircle(const Vec2& center, double radius);

 private:
  Scene* scene_;
};

// Rotation about world z by yaw.
Mat3 YawRotation(double yaw);
// Rotation whose columns are (right, up, normal) for a facade-mounted quad.
Mat3 FrameOf(const Vec3& right, const Vec3& up, const Vec3& normal);

}  // namespace slowmark::sim
