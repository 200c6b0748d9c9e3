// Ray-primitive intersection for the simulator's CPU ray caster.
//
// Rays are world-frame, direction unit length, t in metres. Intersections run in each
// primitive's local frame (Primitive::rot, centre). Quads, disks and cones are two-sided.
#pragma once

#include "tools/simgarden/scene.h"

namespace slowmark::sim {

struct Hit {
  double t = 1e30;      // distance along the ray, m
  int primitive = -1;   // -1: ground plane (z = 0) or nothing
  int face = 0;         // kBox: 0..5 = -x,+x,-y,+y,-z,+z; kCylinder: 0 side, 1 cap
  Vec3 local = Vec3::Zero();   // hit point, primitive's local frame
  Vec3 normal = Vec3::UnitZ(); // world, facing the ray origin
  bool ground = false;
};

// Bounding-sphere test: can the ray hit p closer than t_max?
inline bool MayHit(const Primitive& p, const Vec3& o, const Vec3& d, double t_max) {
  const Vec3 oc = p.bound_center - o;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - p.bound_radius * p.bound_radius;
  if (c > 0 && b < 0) return false;              // outside and pointing away
  const double disc = b * b - c;
  if (disc < 0) return false;
  return b - std::sqrt(disc) < t_max;
}

// Exact intersection; updates *hit when closer than hit->t. Returns true on update.
bool Intersect(const Primitive& p, int index, const Vec3& o, const Vec3& d, double t_min, Hit* hit);

// The ground plane z = 0 (t > t_min).
bool IntersectGround(const Vec3& o, const Vec3& d, double t_min, Hit* hit);

}  // namespace slowmark::sim
