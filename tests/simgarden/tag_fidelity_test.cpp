// Fidelity of the rendered AprilTags: libapriltag must find them where a real camera would,
// and the simulator's truth boxes must agree with the corners it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "anchors/apriltag_detector.h"
#include "core/camera.h"
#include "tools/simgarden/builder.h"
#include "tools/simgarden/renderer.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::sim {
namespace {

struct Case {
  double px_per_cell = 0;
  double angle_deg = 0;
  bool qualifies = false;  // faces within 45 deg, >= 3 px per cell, visible
  bool detected = false;
  double corner_error = 0;  // px, max over corners
};

CameraPose PoseAt(const Vec2& p, double yaw) {
  CameraPose pose;
  pose.position = Vec3(p.x(), p.y(), 0.3);
  pose.world_from_camera = YawRotation(yaw) * CameraFromRobotForward().transpose();
  return pose;
}

// Renders views from random free positions in front of the tags and detects them.
std::vector<Case> RunCases(const Scene& scene, const CameraModel& camera, int views, uint64_t seed) {
  const Renderer renderer(scene, MakeLighting("sunny"));
  AprilTagDetector detector;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::vector<Case> cases;
  for (int v = 0; v < views; ++v) {
    const TagBoard& tag = scene.tags[v % scene.tags.size()];
    // A position 1..5 m in front of the tag, up to 60 deg off its normal.
    Vec2 p;
    for (int tries = 0; tries < 1000; ++tries) {
      const double dist = 1.0 + 4.0 * uni(rng), off = (uni(rng) * 2 - 1) * 60 * kPi / 180;
      const Vec2 n = tag.normal.head<2>().normalized();
      const Vec2 dir(std::cos(off) * n.x() - std::sin(off) * n.y(), std::sin(off) * n.x() + std::cos(off) * n.y());
      p = tag.center.head<2>() + dist * dir;
      if (scene.IsFree(p, 0.3)) break;
    }
    const CameraPose pose = PoseAt(p, (uni(rng) * 2 - 1) * kPi);
    SensorOptions sensor;
    sensor.noise_seed = seed + v;
    const cv::Mat image = renderer.Develop(renderer.RenderRadiance(camera, pose, 0, SimulateOptions().samples), sensor);
    const std::vector<AnchorDetection> found = detector.Detect(image, true);
    const std::vector<Vec3> corners = tag.BorderCorners();
    Box box;
    if (!ProjectBox(camera, pose, corners, 1, &box)) continue;
    Case c;
    const Vec3 to_cam = (pose.position - tag.center).normalized();
    c.angle_deg = std::acos(std::clamp(to_cam.dot(tag.normal), -1.0, 1.0)) * 180 / kPi;
    c.px_per_cell = std::min(box.w, box.h) / 8.0;
    c.qualifies = c.angle_deg <= 45 && c.px_per_cell >= 3.0 &&
                  RegionVisible(renderer, camera, pose, corners, tag.normal, 0);
    for (const AnchorDetection& d : found) {
      if (d.id != tag.id) continue;
      c.detected = true;
      // Corner agreement: each truth corner against the nearest detected corner.
      const Mat3 cam_from_world = pose.world_from_camera.transpose();
      for (const Vec3& w : corners) {
        Eigen::Vector2d px;
        camera.Project(cam_from_world * (w - pose.position), &px);
        double best = 1e9;
        for (const auto& q : d.corners) {
          double du = std::abs(q.x() - px.x());
          du = std::min(du, std::abs(du - camera.width));
          best = std::min(best, std::hypot(du, q.y() - px.y()));
        }
        c.corner_error = std::max(c.corner_error, best);
      }
    }
    cases.push_back(c);
  }
  return cases;
}

TEST(TagFidelity, LibapriltagFindsRenderedTagsAndTruthCornersAgree) {
  SceneOptions so;
  so.name = "sim18";
  const Scene scene = BuildScene(so);
  const CameraModel camera = SimulateOptions().Camera();
  const std::vector<Case> cases = RunCases(scene, camera, 36, 11);
  int qualifying = 0, detected = 0;
  double worst_corner = 0;
  std::map<int, std::pair<int, int>> by_cells;  // floor(px per cell) -> (detected, total)
  for (const Case& c : cases) {
    auto& bin = by_cells[int(std::floor(c.px_per_cell))];
    bin.second++;
    if (c.detected) bin.first++;
    if (!c.qualifies) continue;
    ++qualifying;
    if (c.detected) {
      ++detected;
      worst_corner = std::max(worst_corner, c.corner_error);
    }
  }
  for (const auto& [cells, counts] : by_cells)
    std::printf("px/cell %d: detected %d of %d\n", cells, counts.first, counts.second);
  std::printf("qualifying views: %d, detected: %d, worst corner error %.2f px\n", qualifying, detected, worst_corner);
  ASSERT_GE(qualifying, 10) << "too few views qualify to judge the detection rate";
  EXPECT_GE(double(detected) / qualifying, 0.90) << detected << " of " << qualifying;
  EXPECT_LE(worst_corner, 2.0);
}

}  // namespace
}  // namespace slowmark::sim
