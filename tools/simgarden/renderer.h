// The simulator's CPU ray caster: panoramas, pinhole views, top-down maps, truth boxes and
// visibility. Deterministic: the same scene, pose, time and seed give the same pixels.
//
// Speed: rays from the camera test only the primitives whose azimuth range (seen from the
// camera) covers the ray's azimuth (360 one-degree bins, built per frame); shadow rays test
// the primitives found in a grid in light space; the lawn's ambient occlusion is precomputed.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/geometry.h"
#include "tools/simgarden/scene.h"
#include "tools/simgarden/shading.h"

namespace slowmark::sim {

// Where the camera is and how it is turned: world_from_camera maps camera-frame (OpenCV)
// directions to the world.
struct CameraPose {
  Vec3 position = Vec3(0, 0, 0.3);  // m
  Mat3 world_from_camera = Mat3::Identity();
};

// The sensor: what turns radiance into 8-bit pixels.
struct SensorOptions {
  float exposure_gain = 1.0f;  // multiplies Lighting::exposure (auto-exposure changes)
  float blur_sigma = 0.5f;     // optics, pixels
  bool noise = true;           // Gaussian read noise + shot noise
  uint64_t noise_seed = 1;
  void Check() const;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const Lighting& lighting);

  // Linear radiance (CV_32FC3, RGB) of the view; `time` places dynamic objects (s).
  // `samples` per pixel side (1 = one ray per pixel, 2 = 2x2 supersampling).
  cv::Mat RenderRadiance(const CameraModel& camera, const CameraPose& pose, double time,
                         int samples = 1, bool parallel = true) const;
  // Radiance -> 8-bit BGR with exposure, optics blur, noise and sRGB gamma.
  cv::Mat Develop(const cv::Mat& radiance, const SensorOptions& sensor) const;

  // Orthographic view from above, metres_per_pixel; north up. Returns BGR 8-bit.
  cv::Mat TopDown(double metres_per_pixel) const;

  // True when something lies between `from` and `to` (ignoring the last `tolerance` m).
  bool Occluded(const Vec3& from, const Vec3& to, double time, double tolerance = 0.03) const;

  const Scene& scene() const { return scene_; }
  const Lighting& lighting() const { return light_; }
  // The static primitives plus the dynamic ones (walkers) at `time`.
  std::vector<Primitive> PrimitivesAt(double time) const;

 private:
  struct Frame;
  Rgb Shade(const Frame& frame, const Vec3& o, const Vec3& d, double pixel_angle) const;
  // `self`: a primitive that does not shadow itself (foliage, lit through its leaves).
  bool InShadow(const Frame& frame, const Vec3& p, int self = -1) const;
  float GroundOcclusion(const Vec2& p) const;
  void BuildShadowGrid();
  void BuildAmbientOcclusion();

  const Scene& scene_;
  Lighting light_;
  int static_count_ = 0;
  // Light-space grid for shadow rays over the static primitives.
  Vec3 light_u_, light_v_;
  double grid_min_u_ = 0, grid_min_v_ = 0, grid_cell_ = 0.5;
  int grid_nu_ = 0, grid_nv_ = 0;
  std::vector<std::vector<int>> grid_;
  // Ambient occlusion of the ground, 0.2 m cells over the scene extent.
  cv::Mat ground_ao_;
  double ao_cell_ = 0.2;
};

// The truth box of a world-space polygon seen by the camera: the bounding box of the
// projected vertices (tags: the 4 corners) or of points along its edges (`edge_samples` > 1,
// for regions whose edges curve on a panorama). Panorama boxes that cross the seam get
// x + w > width. Returns false when a point cannot be projected.
bool ProjectBox(const CameraModel& camera, const CameraPose& pose, const std::vector<Vec3>& corners,
                int edge_samples, Box* box);

// Visible: faces the camera, lies fully inside the image rows (and columns for non-panorama),
// and at least half of a 5 x 5 grid of its points is not occluded.
bool RegionVisible(const Renderer& renderer, const CameraModel& camera, const CameraPose& pose,
                   const std::vector<Vec3>& corners, const Vec3& normal, double time);

}  // namespace slowmark::sim
