// Materials, sky and lighting of the simulator (all in linear RGB).
//
// Lighting conditions (--condition) follow the look of real garden recordings:
//   sunny     high sun from the south-east, hard cast shadows, blue sky with few clouds
//   overcast  no direct sun, bright grey sky, soft ambient light only
//   evening   low warm sun from the west, long shadows, orange horizon
//   dusk      sun below the horizon, dim bluish light, dark sky (the camera gains up: noisier)
#pragma once

#include <Eigen/Core>
#include <string>

#include "tools/simgarden/raycast.h"
#include "tools/simgarden/scene.h"

namespace slowmark::sim {

using Rgb = Eigen::Vector3f;

struct Lighting {
  std::string condition = "sunny";
  Vec3 to_sun = Vec3(0.5, -0.5, 0.7).normalized();  // unit vector towards the sun
  Rgb sun = {3.0f, 2.85f, 2.6f};                     // direct irradiance (0: no direct light)
  Rgb sky_zenith = {0.25f, 0.45f, 0.95f};
  Rgb sky_horizon = {0.75f, 0.85f, 1.0f};
  Rgb ambient = {0.55f, 0.62f, 0.75f};               // sky light on an up-facing surface
  Rgb bounce = {0.12f, 0.16f, 0.08f};                // light reflected from the lawn
  float cloud_cover = 0.25f;                         // 0..1
  float exposure = 0.9f;                             // camera gain for this condition
  float noise_sigma = 1.5f;                          // sensor noise, 8-bit levels
  bool shadows = true;
};

// Throws UsageError for an unknown condition name.
Lighting MakeLighting(const std::string& condition);
const std::vector<std::string>& ConditionNames();

// Diffuse albedo at a hit; `footprint` is the pixel's size on the surface (m), used to
// band-limit textures. `*mirror` receives how much of the sky the surface reflects (glass).
Rgb Albedo(const Scene& scene, const std::vector<Primitive>& prims, const Hit& hit, const Vec3& world_point,
           double footprint, float* mirror);

Rgb SkyRadiance(const Lighting& light, const Vec3& dir);
// Distant tree line and roofs on a ring around the garden; returns false where the ray
// passes above it. `t_limit`: only hits nearer than this count.
bool BackdropRadiance(const Scene& scene, const Lighting& light, const Vec3& o, const Vec3& d,
                      double t_limit, Rgb* radiance, double* t);

}  // namespace slowmark::sim
