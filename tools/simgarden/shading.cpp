#include "tools/simgarden/shading.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "tools/simgarden/noise.h"

namespace slowmark::sim {
namespace {

struct SurfaceCoords {
  double s = 0, t = 0;    // m, from the face's bottom-left
  double cs = 0, ct = 0;  // m, from the face's centre
  double w = 1, h = 1;    // face size, m
};

SurfaceCoords CoordsOf(const Primitive& p, const Hit& hit) {
  SurfaceCoords c;
  const Vec3& l = hit.local;
  switch (p.shape) {
    case Shape::kBox: {
      const int a = hit.face / 2;
      const int i = a == 0 ? 1 : 0, j = a == 2 ? 1 : 2;
      c.cs = l[i];
      c.ct = l[j];
      c.w = 2 * p.half[i];
      c.h = 2 * p.half[j];
      break;
    }
    case Shape::kQuad:
      c.cs = l.x();
      c.ct = l.y();
      c.w = 2 * p.half.x();
      c.h = 2 * p.half.y();
      break;
    case Shape::kCylinder:
      c.cs = std::atan2(l.y(), l.x()) * p.half.x();
      c.ct = l.z();
      c.w = 2 * kPi * p.half.x();
      c.h = p.half.z();
      c.s = c.cs;
      c.t = c.ct;
      return c;
    default:
      c.cs = l.x();
      c.ct = l.y();
      break;
  }
  c.s = c.cs + 0.5 * c.w;
  c.t = c.ct + 0.5 * c.h;
  return c;
}

float Clamp01(float x) { return std::min(1.0f, std::max(0.0f, x)); }
Rgb Mix(const Rgb& a, const Rgb& b, float t) { return a + (b - a) * t; }

Rgb Lawn(const Vec3& p, double fp, uint32_t seed) {
  const float x = float(p.x()), y = float(p.y()), f = float(fp);
  const Rgb base(0.055f, 0.12f, 0.025f);
  const float patches = Fbm2(x, y, 0.35f, 3, f, seed);
  const float fine = Fbm2(x, y, 9.0f, 4, f, seed + 7);
  const float blades = Fbm2(x, y, 45.0f, 2, f, seed + 13);
  Rgb c = base * (0.62f + 0.8f * patches);
  c = Mix(c, Rgb(0.16f, 0.17f, 0.06f), Clamp01((patches - 0.68f) * 4.0f));  // dry patches
  c *= 0.75f + 0.5f * fine;
  c *= 0.8f + 0.4f * blades;
  // Mowing stripes, 0.8 m wide, faded with distance like the sheen they come from.
  const float stripe = SoftStep(0.5f, std::fmod(std::fabs(x) / 0.8f, 2.0f) * 0.5f, f / 1.6f + 0.02f);
  c *= 0.93f + 0.12f * stripe;
  // Daisies: small white dots in 4 cm cells, visible only near the camera.
  if (f < 0.012f) {
    const float cx = x * 25.0f, cy = y * 25.0f;
    const int ix = int(std::floor(cx)), iy = int(std::floor(cy));
    if (HashUnit(ix, iy, 7, seed) < 0.025f) {
      const float dx = cx - ix - 0.5f, dy = cy - iy - 0.5f;
      const float dot = 1.0f - SoftStep(0.22f, std::sqrt(dx * dx + dy * dy), f * 25.0f);
      c = Mix(c, Rgb(0.7f, 0.7f, 0.6f), dot * (1 - f / 0.012f));
    }
  }
  return c;
}

Rgb Bricks(const Surface& s, const SurfaceCoords& c, double fp) {
  const float row_h = 0.0755f * s.scale, len = 0.225f * s.scale, mortar = 0.012f * s.scale;
  const float t = float(c.t) / row_h;
  const float row = std::floor(t);
  const float u = float(c.s) / len + (int(row) % 2 ? 0.5f : 0.0f);
  const float col = std::floor(u);
  const float f = float(fp);
  const float in_v = SoftStep(mortar / row_h, t - row, f / row_h) * (1 - SoftStep(1 - mortar / row_h, t - row, f / row_h));
  const float in_u = SoftStep(mortar / len, u - col, f / len) * (1 - SoftStep(1 - mortar / len, u - col, f / len));
  const float var = HashUnit(int(col), int(row), 3, s.seed);
  Rgb brick = s.color_a * (0.75f + 0.5f * var);
  brick *= 0.85f + 0.3f * Fbm2(float(c.s), float(c.t), 20.0f, 2, f, s.seed);
  return Mix(s.color_b, brick, in_u * in_v);
}

Rgb Planks(const Surface& s, const SurfaceCoords& c, double fp, bool vertical) {
  const float along = float(vertical ? c.t : c.s), across = float(vertical ? c.s : c.t);
  const float w = std::max(0.03f, s.scale), f = float(fp);
  const float u = across / w, board = std::floor(u);
  const float gap = 0.06f;
  const float in = SoftStep(gap, u - board, f / w) * (1 - SoftStep(1 - gap, u - board, f / w));
  const float var = HashUnit(int(board), 0, 5, s.seed);
  const float grain = Fbm2(across * 6.0f, along * 0.6f + var * 10, 4.0f, 3, f, s.seed);
  const Rgb wood = s.color_a * (0.8f + 0.35f * var) * (0.8f + 0.4f * grain);
  return Mix(s.color_b * 0.5f, wood, in);
}

Rgb Tiles(const Surface& s, const SurfaceCoords& c, double fp) {
  const float size = s.scale, f = float(fp), grout = 0.015f;
  const float u = float(c.s) / size, v = float(c.t) / size;
  const float iu = std::floor(u), iv = std::floor(v);
  const float e = grout / size;
  const float in = SoftStep(e, u - iu, f / size) * (1 - SoftStep(1 - e, u - iu, f / size)) *
                   SoftStep(e, v - iv, f / size) * (1 - SoftStep(1 - e, v - iv, f / size));
  const float var = HashUnit(int(iu), int(iv), 9, s.seed);
  const Rgb tile = s.color_a * (0.8f + 0.35f * var) * (0.85f + 0.3f * Fbm2(float(c.s), float(c.t), 6.0f, 3, f, s.seed));
  return Mix(s.color_b, tile, in);
}

Rgb WindowAlbedo(const Surface& s, const SurfaceCoords& c, double fp, float* mirror) {
  const float f = float(fp), frame = 0.07f;
  const float dx = float(0.5 * c.w - std::abs(c.cs)), dy = float(0.5 * c.h - std::abs(c.ct));
  const float edge = std::min(dx, dy);
  const float mullion = std::min(std::fabs(float(c.cs)), std::fabs(float(c.ct) - 0.15f * float(c.h)));
  const float glass = SoftStep(frame, edge, f) * SoftStep(0.025f, mullion, f);
  *mirror = 0.55f * glass;
  // Curtains: a lighter band at both sides behind the glass.
  const float curtain = SoftStep(0.3f * float(c.w), std::fabs(float(c.cs)), f);
  const Rgb inside = Mix(s.color_a, Rgb(0.35f, 0.30f, 0.25f), 0.6f * curtain);
  return Mix(s.color_b, inside, glass);
}

Rgb DoorAlbedo(const Surface& s, const SurfaceCoords& c, double fp) {
  const float f = float(fp);
  const float dx = float(0.5 * c.w - std::abs(c.cs)), dy = float(0.5 * c.h - std::abs(c.ct));
  const float frame = 1 - SoftStep(0.05f, std::min(dx, dy), f);
  // Two recessed panels per half.
  const float py = std::fmod(float(c.t) / float(c.h) * 2.0f, 1.0f);
  const float px = float(c.s) / float(c.w);
  const float panel = SoftStep(0.12f, px, f) * (1 - SoftStep(0.88f, px, f)) * SoftStep(0.1f, py, f) *
                      (1 - SoftStep(0.9f, py, f));
  Rgb col = Mix(s.color_a, s.color_b, 0.6f * panel);
  col *= 0.9f + 0.2f * Fbm2(float(c.s) * 4, float(c.t) * 0.5f, 8.0f, 2, f, s.seed);
  const float handle = (std::hypot(float(c.cs) - 0.35f * float(c.w), float(c.ct) + 0.02f * float(c.h)) < 0.04f) ? 1.f : 0.f;
  col = Mix(col, Rgb(0.7f, 0.65f, 0.4f), handle);
  return Mix(col, Rgb(0.8f, 0.8f, 0.78f), frame);
}

Rgb Foliage(const Surface& s, const Vec3& p, double fp, bool hedge) {
  const float x = float(p.x()), y = float(p.y()), z = float(p.z()), f = float(fp);
  const float leaf = Fbm3(x, y, z, hedge ? 9.0f : 4.0f, 5, f, s.seed);
  const float clump = Fbm3(x, y, z, 1.2f, 2, f, s.seed + 3);
  Rgb c = s.color_a * (0.45f + 1.1f * leaf) * (0.7f + 0.6f * clump);
  const float hole = Clamp01((0.35f - leaf) * 6.0f);
  c = Mix(c, s.color_b * 0.5f, hole);
  if (!hedge && s.color_b.maxCoeff() > 0.3f) {  // flowering plants
    const float bloom = Fbm3(x, y, z, 12.0f, 1, f, s.seed + 9);
    c = Mix(c, s.color_b, Clamp01((bloom - 0.7f) * 5.0f));
  }
  return c;
}

Rgb TagAlbedo(const Scene& scene, const Surface& s, const SurfaceCoords& c, double fp) {
  const TagBoard& board = scene.tags[s.tag_index];
  const TagTexture& tex = scene.tag_textures[s.tag_index];
  // The tag's total width (10 cells) spans the paper width, its top at the paper's top.
  const double total = board.paper_width;
  const double u = c.s / total;                 // 0..1 across
  const double v = (c.h - c.t) / total;         // 0..1 down from the top
  if (v > 1.0) return s.color_a;                // blank lower part of the sheet
  const double texel0 = total / tex.levels[0].cols;
  int level = 0;
  while (level + 1 < int(tex.levels.size()) && texel0 * (1 << (level + 1)) < fp) ++level;
  const cv::Mat& m = tex.levels[level];
  const float fx = float(u * m.cols - 0.5), fy = float(v * m.rows - 0.5);
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  auto at = [&](int x, int y) {
    x = std::clamp(x, 0, m.cols - 1);
    y = std::clamp(y, 0, m.rows - 1);
    return m.at<float>(y, x);
  };
  const float w = (at(x0, y0) * (1 - ax) + at(x0 + 1, y0) * ax) * (1 - ay) +
                  (at(x0, y0 + 1) * (1 - ax) + at(x0 + 1, y0 + 1) * ax) * ay;
  return Mix(s.color_b, s.color_a, w);
}
}  // namespace

const std::vector<std::string>& ConditionNames() {
  static const std::vector<std::string> names = {"sunny", "overcast", "evening", "dusk"};
  return names;
}

Lighting MakeLighting(const std::string& condition) {
  Lighting l;
  l.condition = condition;
  auto sun_dir = [](double azimuth_deg, double elevation_deg) {
    const double a = azimuth_deg * kPi / 180, e = elevation_deg * kPi / 180;
    return Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  };
  if (condition == "sunny") {
    l.to_sun = sun_dir(-50, 48);
  } else if (condition == "overcast") {
    l.to_sun = sun_dir(-70, 40);
    l.sun = {0, 0, 0};
    l.sky_zenith = {0.75f, 0.77f, 0.80f};
    l.sky_horizon = {0.95f, 0.95f, 0.97f};
    l.ambient = {1.05f, 1.08f, 1.12f};
    l.bounce = {0.10f, 0.13f, 0.07f};
    l.cloud_cover = 1.0f;
    l.exposure = 1.25f;
    l.shadows = false;
  } else if (condition == "evening") {
    l.to_sun = sun_dir(185, 11);
    l.sun = {2.6f, 1.55f, 0.75f};
    l.sky_zenith = {0.22f, 0.30f, 0.62f};
    l.sky_horizon = {1.0f, 0.62f, 0.35f};
    l.ambient = {0.38f, 0.36f, 0.45f};
    l.bounce = {0.10f, 0.09f, 0.05f};
    l.cloud_cover = 0.35f;
    l.exposure = 1.3f;
    l.noise_sigma = 2.2f;
  } else if (condition == "dusk") {
    l.to_sun = sun_dir(200, -4);
    l.sun = {0, 0, 0};
    l.sky_zenith = {0.02f, 0.035f, 0.09f};
    l.sky_horizon = {0.30f, 0.16f, 0.12f};
    l.ambient = {0.07f, 0.08f, 0.13f};
    l.bounce = {0.01f, 0.012f, 0.01f};
    l.cloud_cover = 0.3f;
    l.exposure = 3.5f;
    l.noise_sigma = 4.0f;
    l.shadows = false;
  } else {
    throw UsageError("unknown condition '" + condition + "' (expected sunny, overcast, evening or dusk)");
  }
  return l;
}

Rgb SkyRadiance(const Lighting& light, const Vec3& d) {
  const float e = float(std::max(0.0, d.z()));
  Rgb c = Mix(light.sky_horizon, light.sky_zenith, std::sqrt(e));
  const float cos_sun = float(std::max(0.0, d.dot(light.to_sun)));
  c += light.sun * (0.08f * std::pow(cos_sun, 8.0f) + 0.25f * std::pow(cos_sun, 200.0f));
  if (cos_sun > 0.99995f && light.sun.maxCoeff() > 0) c += light.sun * 6.0f;
  if (light.cloud_cover > 0 && d.z() > 0.01) {
    const float x = float(d.x() / d.z() * 900.0), y = float(d.y() / d.z() * 900.0);
    const float n = Fbm2(x, y, 1.0f / 700.0f, 5, 0.0f, 4242u);
    const float cover = Clamp01((n - (1.0f - light.cloud_cover)) * 3.0f + (light.cloud_cover > 0.95f ? 0.6f : 0.0f));
    const Rgb cloud = light.sun.maxCoeff() > 0 ? Rgb(Rgb(0.95f, 0.95f, 0.97f) + light.sun * 0.08f)
                                               : Rgb(light.sky_horizon * (0.75f + 0.35f * n));
    c = Mix(c, cloud, cover * Clamp01(e * 6.0f));
  }
  return c;
}

bool BackdropRadiance(const Scene& scene, const Lighting& light, const Vec3& o, const Vec3& d,
                      double t_limit, Rgb* radiance, double* t_out) {
  const Vec2 oc = o.head<2>() - scene.backdrop_center;
  const double a = d.head<2>().squaredNorm();
  if (a < 1e-12) return false;
  const double b = oc.dot(d.head<2>());
  const double c = oc.squaredNorm() - scene.backdrop_radius * scene.backdrop_radius;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b + std::sqrt(disc)) / a;
  if (t <= 0 || t >= t_limit) return false;
  const Vec3 p = o + t * d;
  const Vec2 q = p.head<2>() - scene.backdrop_center;
  const float az = float(std::atan2(q.y(), q.x()));  // -pi..pi
  const float u = (az + float(kPi)) * float(scene.backdrop_radius);  // arc length, m
  // Tree line 5..14 m with roofs of neighbouring houses in places.
  const float tree_h = 5.0f + 9.0f * Fbm2(u * 0.02f, 1.3f, 1.0f, 4, 0.0f, 555u);
  const float block = std::floor(u / 14.0f);
  const bool house = HashUnit(int(block), 0, 1, 777u) > 0.72f;
  const float roof_h = 7.0f + 3.0f * HashUnit(int(block), 1, 1, 777u);
  const float z = float(p.z());
  Rgb col;
  if (house && z < roof_h) {
    col = z > roof_h - 2.5f ? Rgb(0.25f, 0.09f, 0.06f) : Rgb(0.55f, 0.52f, 0.46f);
  } else if (z < tree_h) {
    const float n = Fbm2(u * 0.5f, z * 0.5f, 1.0f, 4, 0.0f, 99u);
    col = Rgb(0.04f, 0.09f, 0.035f) * (0.6f + 0.8f * n);
  } else {
    return false;
  }
  const float lit = float(std::max(0.0, -Vec3(q.x(), q.y(), 0).normalized().dot(light.to_sun)));
  Rgb rad = col.cwiseProduct(light.ambient * 0.8f + light.sun * (0.4f * lit));
  // Aerial perspective: distant things fade towards the horizon colour.
  const float haze = 1.0f - std::exp(-float(t) / 350.0f);
  *radiance = Mix(rad, light.sky_horizon * 0.8f, haze);
  *t_out = t;
  return true;
}

Rgb Albedo(const Scene& scene, const std::vector<Primitive>& prims, const Hit& hit,
           const Vec3& world, double fp, float* mirror) {
  *mirror = 0;
  if (hit.ground) {
    const Vec2 g = world.head<2>();
    if (scene.InLawn(g)) return Lawn(world, fp, 17u);
    const float n = Fbm2(float(g.x()), float(g.y()), 12.0f, 3, float(fp), 23u);
    return Rgb(0.32f, 0.30f, 0.27f) * (0.7f + 0.6f * n);
  }
  const Primitive& p = prims[hit.primitive];
  const int si = (p.shape == Shape::kBox && hit.face == 5 && p.surface_top >= 0) ? p.surface_top : p.surface;
  const Surface& s = scene.surfaces[si];
  const SurfaceCoords c = CoordsOf(p, hit);
  const float f = float(fp);
  switch (s.material) {
    case Material::kLawn: return Lawn(world, fp, s.seed);
    case Material::kPatio: return Tiles(s, c, fp);
    case Material::kGravel: return s.color_a * (0.7f + 0.6f * Fbm2(float(world.x()), float(world.y()), 12.0f, 3, f, s.seed));
    case Material::kSoil: {
      Rgb soil = s.color_a * (0.6f + 0.8f * Fbm2(float(world.x()), float(world.y()), 6.0f, 4, f, s.seed));
      const float bloom = Fbm2(float(world.x()), float(world.y()), 9.0f, 2, f, s.seed + 1);
      return Mix(soil, s.color_b, Clamp01((bloom - 0.62f) * 5.0f));
    }
    case Material::kBrick: return Bricks(s, c, fp);
    case Material::kPlaster: return s.color_a * (0.85f + 0.3f * Fbm2(float(c.s), float(c.t), 3.0f, 4, f, s.seed));
    case Material::kRoof: {
      const float row = std::fmod(float(c.t) / 0.3f, 1.0f);
      return Mix(s.color_b, s.color_a, SoftStep(0.15f, row, f / 0.3f)) *
             (0.8f + 0.4f * Fbm2(float(c.s), float(c.t), 2.0f, 3, f, s.seed));
    }
    case Material::kWindow: return WindowAlbedo(s, c, fp, mirror);
    case Material::kDoor: return DoorAlbedo(s, c, fp);
    case Material::kWood: return Planks(s, c, fp, p.shape != Shape::kBox || hit.face < 4);
    case Material::kHedge: return Foliage(s, world, fp, true);
    case Material::kLeaves: return Foliage(s, world, fp, false);
    case Material::kBark: {
      const float streak = Fbm2(float(c.s) * 8.0f, float(c.t) * 0.8f, 3.0f, 3, f, s.seed);
      return s.color_a * (0.6f + 0.8f * streak);
    }
    case Material::kPaint:
      *mirror = 0.08f;
      return s.color_a * (0.95f + 0.1f * Fbm2(float(world.x()), float(world.z()), 3.0f, 2, f, s.seed));
    case Material::kCarGlass: *mirror = 0.5f; return s.color_a;
    case Material::kFabric: {
      const float a = float(std::atan2(hit.local.y(), hit.local.x()) / (2 * kPi) * 8.0);
      return std::fmod(a + 8.0f, 1.0f) < 0.5f ? s.color_a : s.color_b;
    }
    case Material::kPlastic: return s.color_a;
    case Material::kTyre: return s.color_a;
    case Material::kTag: return TagAlbedo(scene, s, c, fp);
    case Material::kSkin: return s.color_a;
    case Material::kCloth: return s.color_a * (0.85f + 0.3f * Fbm2(float(c.s), float(c.t), 10.0f, 2, f, s.seed));
    case Material::kBackdrop: return s.color_a;
  }
  return s.color_a;
}

}  // namespace slowmark::sim
