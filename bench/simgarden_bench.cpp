// Simulator speed: frames per second at the default panorama size (1440 x 240, 2 x 2
// supersampling) and at one ray per pixel, on sim18, rendered + developed (no disk I/O).
// Run: build-bench/bin/simgarden_bench  (configure with -DSLOWMARK_BUILD_BENCH=ON)
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "tools/simgarden/builder.h"
#include "tools/simgarden/renderer.h"
#include "tools/simgarden/simulate.h"
#include "tools/simgarden/trajectory.h"

namespace slowmark::sim {
namespace {

void RenderFrames(benchmark::State& state) {
  SimulateOptions o;
  o.samples = int(state.range(0));
  SceneOptions so;
  so.name = "sim18";
  const Scene scene = BuildScene(so);
  const Renderer renderer(scene, MakeLighting("sunny"));
  TrajectoryOptions to;
  to.frames = 64;
  const std::vector<Pose2> poses = MakeTrajectory(scene, to);
  const CameraModel camera = o.Camera();
  long frames = 0;
  for (auto _ : state) {
    // Frames in parallel, as `slowmark simulate` renders them.
    cv::parallel_for_(cv::Range(0, int(poses.size())), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k) {
        CameraPose pose;
        pose.position = Vec3(poses[k].x, poses[k].y, o.camera_height);
        pose.world_from_camera = YawRotation(poses[k].yaw) * CameraFromRobotForward().transpose();
        SensorOptions sensor;
        sensor.noise_seed = uint64_t(k);
        benchmark::DoNotOptimize(renderer.Develop(renderer.RenderRadiance(camera, pose, 0, o.samples, false), sensor));
      }
    });
    frames += long(poses.size());
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(RenderFrames)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace slowmark::sim

BENCHMARK_MAIN();
