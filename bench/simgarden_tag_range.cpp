// Accuracy experiment: how far away can libapriltag find the simulator's tags?
//
// For each tag of sim18 (A3, A1 and A2 boards), distance 1.5..10 m and view angle 0 or 40 deg
// off the board's normal, a camera with a random heading renders a panorama at 1440 x 240
// (the default) and at 2880 x 480; slowmark's AprilTag detector (2x upsample) runs on it.
// Prints a markdown table of pixels per tag cell and detection per condition.
// Run: bench/simgarden_tag_range.sh (writes docs/results/simgarden_tag_range.md)
#include <cmath>
#include <cstdio>
#include <random>

#include "anchors/apriltag_detector.h"
#include "tools/simgarden/builder.h"
#include "tools/simgarden/renderer.h"
#include "tools/simgarden/simulate.h"

using namespace slowmark;
using namespace slowmark::sim;

int main() {
  SceneOptions so;
  so.name = "sim18";
  const Scene scene = BuildScene(so);
  const Renderer renderer(scene, MakeLighting("sunny"));
  const AprilTagDetector detector;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> heading(-kPi, kPi);
  const double distances[] = {1.5, 2, 3, 4, 5, 6, 8, 10};
  std::printf("| tag | board | width px | distance m | angle deg | px per cell | detected |\n|---|---|---|---|---|---|---|\n");
  for (const TagBoard& tag : scene.tags) {
    for (int width : {1440, 2880}) {
      SimulateOptions o;
      o.width = width;
      o.height = width / 6;
      const CameraModel camera = o.Camera();
      for (double dist : distances)
        for (double angle : {0.0, 40.0}) {
          // Try the angle on either side of the normal; skip when both are blocked.
          bool done = false;
          for (double sign : {1.0, -1.0}) {
            if (done) break;
            const double a = sign * angle * kPi / 180;
            const Vec2 n = tag.normal.head<2>().normalized();
            const Vec2 dir(std::cos(a) * n.x() - std::sin(a) * n.y(), std::sin(a) * n.x() + std::cos(a) * n.y());
            const Vec2 p = tag.center.head<2>() + dist * dir;
            if (!scene.IsFree(p, 0.3, true)) continue;
            CameraPose pose;
            pose.position = Vec3(p.x(), p.y(), o.camera_height);
            pose.world_from_camera = YawRotation(heading(rng)) * CameraFromRobotForward().transpose();
            const std::vector<Vec3> corners = tag.BorderCorners();
            if (!RegionVisible(renderer, camera, pose, corners, tag.normal, 0)) continue;
            Box box;
            ProjectBox(camera, pose, corners, 1, &box);
            SensorOptions sensor;
            const cv::Mat image = renderer.Develop(renderer.RenderRadiance(camera, pose, 0, o.samples), sensor);
            bool found = false;
            for (const AnchorDetection& d : detector.Detect(image, true)) found |= d.id == tag.id;
            std::printf("| %d | %.0f x %.0f mm | %d | %.1f | %.0f | %.1f | %s |\n", tag.id, tag.paper_width * 1000,
                        tag.paper_height * 1000, width, dist, angle, std::min(box.w, box.h) / 8, found ? "yes" : "no");
            std::fflush(stdout);
            done = true;
          }
        }
    }
  }
  return 0;
}
