#include "tools/simgarden/raycast.h"

#include <cmath>

namespace slowmark::sim {
namespace {

bool IntersectBox(const Vec3& h, const Vec3& o, const Vec3& d, double t_min, double* t, int* face) {
  double t0 = t_min, t1 = 1e30;
  int f0 = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < -h[a] || o[a] > h[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (-h[a] - o[a]) * inv, tb = (h[a] - o[a]) * inv;
    int fa = 2 * a, fb = 2 * a + 1;
    if (ta > tb) {
      std::swap(ta, tb);
      std::swap(fa, fb);
    }
    if (ta > t0) {
      t0 = ta;
      f0 = fa;
    }
    if (tb < t1) t1 = tb;
    if (t0 > t1) return false;
  }
  if (f0 < 0) return false;  // origin inside the box: not rendered from inside
  *t = t0;
  *face = f0;
  return true;
}

bool IntersectCylinder(const Vec3& h, const Vec3& o, const Vec3& d, double t_min, double t_best,
                       double* t, int* face) {
  const double r = h.x(), len = h.z();
  bool found = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-15) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      for (double tc : {(-b - s) / a, (-b + s) / a}) {
        if (tc <= t_min || tc >= t_best) continue;
        const double z = o.z() + tc * d.z();
        if (z < 0 || z > len) continue;
        *t = t_best = tc;
        *face = 0;
        found = true;
        break;
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double zc : {0.0, len}) {
      const double tc = (zc - o.z()) / d.z();
      if (tc <= t_min || tc >= t_best) continue;
      const double x = o.x() + tc * d.x(), y = o.y() + tc * d.y();
      if (x * x + y * y > r * r) continue;
      *t = t_best = tc;
      *face = 1;
      found = true;
    }
  }
  return found;
}

bool IntersectEllipsoid(const Vec3& h, const Vec3& o, const Vec3& d, double t_min, double* t) {
  const Vec3 os = o.cwiseQuotient(h), ds = d.cwiseQuotient(h);
  const double a = ds.squaredNorm(), b = os.dot(ds), c = os.squaredNorm() - 1;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  double tc = (-b - s) / a;
  if (tc <= t_min) tc = (-b + s) / a;
  if (tc <= t_min) return false;
  *t = tc;
  return true;
}

bool IntersectPlaneZ(const Vec3& o, const Vec3& d, double t_min, double* t) {
  if (std::abs(d.z()) < 1e-15) return false;
  const double tc = -o.z() / d.z();
  if (tc <= t_min) return false;
  *t = tc;
  return true;
}

bool IntersectCone(const Vec3& h, const Vec3& o, const Vec3& d, double t_min, double t_best,
                   double* t) {
  // Lateral surface x^2 + y^2 = (k z)^2 with z in [-height, 0], k = radius / height.
  const double k = h.x() / h.z(), k2 = k * k;
  const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
  const double b = o.x() * d.x() + o.y() * d.y() - k2 * o.z() * d.z();
  const double c = o.x() * o.x() + o.y() * o.y() - k2 * o.z() * o.z();
  if (std::abs(a) < 1e-15) return false;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  double r0 = (-b - s) / a, r1 = (-b + s) / a;
  if (r0 > r1) std::swap(r0, r1);
  for (double tc : {r0, r1}) {
    if (tc <= t_min || tc >= t_best) continue;
    const double z = o.z() + tc * d.z();
    if (z > 0 || z < -h.z()) continue;
    *t = tc;
    return true;
  }
  return false;
}

Vec3 LocalNormal(const Primitive& p, const Vec3& l, int face) {
  switch (p.shape) {
    case Shape::kBox: {
      Vec3 n = Vec3::Zero();
      n[face / 2] = (face % 2) ? 1.0 : -1.0;
      return n;
    }
    case Shape::kCylinder:
      return face == 1 ? Vec3(0, 0, l.z() > 0.5 * p.half.z() ? 1 : -1) : Vec3(l.x(), l.y(), 0).normalized();
    case Shape::kEllipsoid: return l.cwiseQuotient(p.half.cwiseProduct(p.half)).normalized();
    case Shape::kQuad:
    case Shape::kDisk: return Vec3::UnitZ();
    case Shape::kCone: {
      const double k = p.half.x() / p.half.z();
      return Vec3(l.x(), l.y(), k * k * l.z()).normalized() * -1.0;
    }
  }
  return Vec3::UnitZ();
}
}  // namespace

bool Intersect(const Primitive& p, int index, const Vec3& o_world, const Vec3& d_world,
               double t_min, Hit* hit) {
  const Vec3 o = p.rot.transpose() * (o_world - p.center);
  const Vec3 d = p.rot.transpose() * d_world;
  double t = 0;
  int face = 0;
  bool ok = false;
  switch (p.shape) {
    case Shape::kBox: ok = IntersectBox(p.half, o, d, t_min, &t, &face); break;
    case Shape::kCylinder: ok = IntersectCylinder(p.half, o, d, t_min, hit->t, &t, &face); break;
    case Shape::kEllipsoid: ok = IntersectEllipsoid(p.half, o, d, t_min, &t); break;
    case Shape::kQuad: {
      ok = IntersectPlaneZ(o, d, t_min, &t);
      if (ok) {
        const Vec3 l = o + t * d;
        ok = std::abs(l.x()) <= p.half.x() && std::abs(l.y()) <= p.half.y();
      }
      break;
    }
    case Shape::kDisk: {
      ok = IntersectPlaneZ(o, d, t_min, &t);
      if (ok) {
        const double r2 = (o + t * d).head<2>().squaredNorm();
        ok = r2 <= p.half.x() * p.half.x() && r2 >= p.half.y() * p.half.y();
      }
      break;
    }
    case Shape::kCone: ok = IntersectCone(p.half, o, d, t_min, hit->t, &t); break;
  }
  if (!ok || t >= hit->t) return false;
  hit->t = t;
  hit->primitive = index;
  hit->face = face;
  hit->ground = false;
  hit->local = o + t * d;
  Vec3 n = p.rot * LocalNormal(p, hit->local, face);
  if (n.dot(d_world) > 0) n = -n;
  hit->normal = n;
  return true;
}

bool IntersectGround(const Vec3& o, const Vec3& d, double t_min, Hit* hit) {
  if (d.z() >= -1e-12) return false;
  const double t = -o.z() / d.z();
  if (t <= t_min || t >= hit->t) return false;
  hit->t = t;
  hit->primitive = -1;
  hit->ground = true;
  hit->local = o + t * d;
  hit->normal = Vec3::UnitZ();
  return true;
}

}  // namespace slowmark::sim
