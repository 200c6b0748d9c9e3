#include "localize/binary/bit_selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <random>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark::binary {

void LocalizationTaskOptions::Check() const {
  const char* o = "LocalizationTaskOptions";
  CheckOption(tasks >= 1 && tasks <= 1000000, o, "tasks", "must be 1..1000000", tasks);
  CheckOption(viewpoints >= 1 && viewpoints <= kMaxFrames, o, "viewpoints", "must be 1..1000000", viewpoints);
  CheckOption(viewpoint_stride >= 1 && viewpoint_stride <= kMaxFrames, o, "viewpoint_stride",
              "must be 1..1000000", viewpoint_stride);
  CheckOption(success_radius > 0, o, "success_radius", "must be > 0", success_radius);
  CheckOption(threads >= 0 && threads <= kMaxThreads, o, "threads", "must be 0..1024", threads);
  filter.Check();
}

Pose2 RelativePose(const Pose2& a, const Pose2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y, c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(b.yaw - a.yaw)};
}

TaskReport RunLocalizationTasks(const BinaryMap& map, const RunSequence& run,
                                const LocalizationTaskOptions& options) {
  options.Check();
  const long span = long(options.viewpoints - 1) * options.viewpoint_stride + 1;
  const long n = long(run.codes.size());
  if (long(run.truth.size()) != n || n < span)
    throw Error("RunLocalizationTasks: the run is shorter than one task (" + std::to_string(n) +
                " frames, need " + std::to_string(span) + ")");
  if (options.use_odometry && long(run.odometry.size()) != n)
    throw Error("RunLocalizationTasks: use_odometry needs odometry for every frame");
  std::mt19937_64 rng(options.random_seed);
  std::uniform_int_distribution<long> start_of(0, n - span);
  std::vector<long> starts(size_t(options.tasks));
  for (long& s : starts) s = start_of(rng);

  TaskReport report;
  report.final_errors.assign(starts.size(), 0);
  std::vector<std::vector<double>> curves(starts.size());
  std::vector<double> seconds(starts.size(), 0);
  const int old_threads = cv::getNumThreads();
  if (options.threads > 0) cv::setNumThreads(options.threads);
  cv::parallel_for_(cv::Range(0, options.tasks), [&](const cv::Range& range) {
    for (int t = range.start; t < range.end; ++t) {
      ParticleFilterOptions fo = options.filter;
      fo.random_seed = options.filter.random_seed + uint64_t(t);
      ParticleFilter filter(map, fo);
      std::vector<double>& curve = curves[size_t(t)];
      const auto begin = std::chrono::steady_clock::now();
      for (int v = 0; v < options.viewpoints; ++v) {
        const long f = starts[size_t(t)] + long(v) * options.viewpoint_stride;
        MotionInput motion;
        if (v > 0) {
          const long prev = f - options.viewpoint_stride;
          if (options.use_odometry) {
            motion.odometry_delta = RelativePose(run.odometry[size_t(prev)], run.odometry[size_t(f)]);
            filter.Motion(motion);
          } else {
            // One motion-bit step per frame since the previous viewpoint.
            for (long g = prev + 1; g <= f; ++g) {
              motion.moving = run.moving.empty() ? std::nullopt : run.moving[size_t(g)];
              filter.Motion(motion);
            }
          }
        }
        filter.Perception(run.codes[size_t(f)]);
        filter.SensorReset(run.codes[size_t(f)]);
        const PositionEstimate e = filter.Estimate();
        curve.push_back((Eigen::Vector2d(e.x, e.y) - run.truth[size_t(f)]).norm());
      }
      seconds[size_t(t)] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      report.final_errors[size_t(t)] = curve.back();
    }
  });
  if (options.threads > 0) cv::setNumThreads(old_threads);
  int ok = 0;
  for (double e : report.final_errors) ok += e < options.success_radius;
  report.success_ratio = double(ok) / options.tasks;
  std::vector<double> sorted = report.final_errors;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  report.median_final_error = sorted[sorted.size() / 2];
  report.mean_error_curve.assign(size_t(options.viewpoints), 0);
  for (const auto& c : curves)
    for (size_t v = 0; v < c.size(); ++v) report.mean_error_curve[v] += c[v] / options.tasks;
  report.seconds_per_viewpoint = std::accumulate(seconds.begin(), seconds.end(), 0.0) /
                                 (double(options.tasks) * options.viewpoints);
  return report;
}

std::vector<int> RandomRemovalOrder(int bits, uint64_t random_seed) {
  std::vector<int> order(static_cast<size_t>(bits));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(random_seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

Code MaskAfterRemoval(int bits, const std::vector<int>& order, int removed) {
  SLOWMARK_CHECK(removed >= 0 && removed <= int(order.size())) << "removal count";
  Code mask = LowMask(bits);
  for (int i = 0; i < removed; ++i) mask &= ~(Code(1) << order[size_t(i)]);
  return mask;
}

std::vector<int> PlannedRemovalOrder(const BinaryMap& map, const RunSequence& validation,
                                     const LocalizationTaskOptions& options, int max_removed,
                                     std::vector<double>* scores) {
  const int bits = map.bits();
  CheckOption(max_removed >= 0 && max_removed < map.active_bits(), "PlannedRemovalOrder",
              "max_removed", "must be in 0..active bits − 1", max_removed);
  std::vector<int> order;
  Code mask = map.active_mask();
  Progress progress("planned bit removal", max_removed, DefaultProgressOptions());
  for (int step = 0; step < max_removed; ++step) {
    int best_bit = -1;
    double best_ratio = -1, best_error = 1e300;
    for (int b = 0; b < bits; ++b) {
      if (!((mask >> b) & 1)) continue;
      BinaryMap candidate = map;
      candidate.SetActiveMask(mask & ~(Code(1) << b));
      const TaskReport r = RunLocalizationTasks(candidate, validation, options);
      if (r.success_ratio > best_ratio ||
          (r.success_ratio == best_ratio && r.median_final_error < best_error)) {
        best_bit = b;
        best_ratio = r.success_ratio;
        best_error = r.median_final_error;
      }
    }
    order.push_back(best_bit);
    mask &= ~(Code(1) << best_bit);
    if (scores) scores->push_back(best_ratio);
    progress.Advance();
  }
  progress.Finish();
  return order;
}

}  // namespace slowmark::binary
