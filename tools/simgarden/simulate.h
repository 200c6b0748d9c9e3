// `slowmark simulate`: renders a recording of a robot driving through a garden scene.
//
// Output (docs/formats.md): a recording folder (recording.json, frames.csv with truth pose,
// odometry and zone, images/), truth.csv (tag and landmark boxes per frame), scene.json
// (tags, landmark regions, zones, lawn, in world metres), map.png (top-down view, see
// MapGeometry) and, with pinhole = true, a nested pinhole/ recording of forward views.
// Deterministic for a seed; frames render in parallel.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/geometry.h"
#include "core/truth.h"
#include "tools/simgarden/scene.h"

namespace slowmark::sim {

struct SimulateOptions {
  std::string scene = "sim18";          // small | sim18 | big
  std::string trajectory = "random";    // random | border | infield | grid | stripes
  int frames = 0;                        // 0 = the trajectory's default; at most 1000000 (kMaxFrames)
  bool anchors = true;                   // AprilTag boards present
  std::string condition = "sunny";      // sunny | overcast | evening | dusk
  bool dynamic = false;                  // people walking, furniture moved
  uint64_t random_seed = 1;
  int width = 1440;                      // panorama width, px (360 degrees)
  int height = 240;                      // panorama height, px (square pixels: 60 deg at 6:1)
  // Latitude of the panorama's middle row: the camera looks 10 deg up, so rows span -20..+40
  // deg and boards 0.5-1.5 m up stay in view from 1.5 m away (a mower sees little below).
  double center_elevation_deg = 10;
  int samples = 2;                       // supersampling per pixel side, 1..4 (1 = fastest)
  bool pinhole = false;                  // also render forward pinhole views (photogrammetry)
  int pinhole_width = 640, pinhole_height = 480;  // px, 16..16384
  double pinhole_fov_deg = 90;          // horizontal
  double frame_rate = 5.0;               // Hz, finite, in (0, 1000]
  double camera_height = 0.30;           // m, in (0.05, 100]
  double vibration_deg = 0.8;            // pitch/roll standard deviation, degrees (0..45)
  std::string image_extension = ".jpg";  // .jpg or .png
  // Zone grid (issue 27, the zone-scaling experiment): when both are > 0, the scene's named
  // zones are replaced by zone_grid_cols x zone_grid_rows equal cells over the lawn's bounding
  // box, named "c<col>r<row>" (1-based, col along x, row along y); cells off the lawn get no
  // frames. 0 x 0: the scene's own zones.
  int zone_grid_cols = 0, zone_grid_rows = 0;  // 0 or 1..100 each
  bool overwrite = false;
  void Check() const;
  CameraModel Camera() const;  // the panorama these options render (square pixels)
};

struct SimulateReport {
  int frames = 0;
  double seconds = 0;          // wall time of rendering
  double path_length = 0;      // m
  std::vector<int> tag_visible_frames;       // per tag (scene order)
  std::vector<int> landmark_visible_frames;  // per landmark
};

SimulateReport Simulate(const SimulateOptions& options, const std::filesystem::path& out);

// The zone grid of SimulateOptions over `lawn`'s bounding box.
std::vector<Zone> ZoneGrid(const std::vector<Vec2>& lawn, int cols, int rows);

// Geometry of map.png: pixel (u, v) = ((x - min_x) / mpp, (max_y - y) / mpp).
struct MapGeometry {
  double min_x = 0, max_y = 0, metres_per_pixel = 0.05;
  cv::Point2f ToPixel(double x, double y) const {
    return {float((x - min_x) / metres_per_pixel), float((max_y - y) / metres_per_pixel)};
  }
};

}  // namespace slowmark::sim
