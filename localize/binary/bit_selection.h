// Localization tasks and bit selection (ICRA 2010 §IV-A, §IV-D, §IV-E).
//
// A localization task: the particle filter starts with no knowledge of the pose (particles
// uniform over the map), runs over `viewpoints` consecutive viewpoints (every
// `viewpoint_stride`-th frame) of a localization run, and succeeds when the error of its final
// estimate is below `success_radius` metres (the paper: 200 m, 1 % of its 20 km trajectory).
// The success ratio is the share of successful tasks among `tasks` tasks whose start frames
// are drawn uniformly with `random_seed` (so different maps or options meet the same tasks).
//
// Bit selection with K' = K − ΔK binary maps:
//   random  — remove ΔK maps chosen uniformly at random (§IV-D);
//   planned — remove maps chosen by simulated experiences on a validation run (§IV-E). The
//             paper scores every candidate reduced map by its success ratio over 100 virtual
//             tasks; searching all C(K, ΔK) subsets is infeasible, so we remove maps greedily:
//             at each step every remaining map is tried, the one whose removal leaves the
//             highest validation success ratio (ties: lowest median final error) goes.
#pragma once

#include <vector>

#include "localize/binary/particle_filter.h"

namespace slowmark::binary {

// A localization run prepared for tasks: per frame the code, the truth position and the motion
// since the previous frame.
struct RunSequence {
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> truth;   // m, world
  std::vector<Pose2> odometry;          // absolute odometry poses (empty: none)
  std::vector<std::optional<bool>> moving;  // optical-flow motion bits (empty: none)
};

struct LocalizationTaskOptions {
  int tasks = 100;               // number of tasks (max 1000000)
  int viewpoints = 100;          // viewpoints per task (max 1000000)
  int viewpoint_stride = 1;      // frames between consecutive viewpoints (max 1000000)
  double success_radius = 1.0;   // m, final error below which a task succeeds
  bool use_odometry = true;      // false: motion bits (RunSequence::moving) drive the motion update
  int threads = 0;               // tasks run in parallel on this many threads (0 = OpenCV default); max 1024
  uint64_t random_seed = 7;      // task starts; task t's filter gets filter.random_seed + t
  ParticleFilterOptions filter;
  void Check() const;
};

struct TaskReport {
  double success_ratio = 0;
  double median_final_error = 0;        // m
  std::vector<double> final_errors;     // m, per task
  std::vector<double> mean_error_curve; // m, mean error per viewpoint index over the tasks
  double seconds_per_viewpoint = 0;     // wall time of Step + Estimate, per viewpoint and thread
};

// The odometry increment from pose a to pose b, in a's frame.
Pose2 RelativePose(const Pose2& a, const Pose2& b);

TaskReport RunLocalizationTasks(const BinaryMap& map, const RunSequence& run,
                                const LocalizationTaskOptions& options);

// Bit indices in the order they are removed.
std::vector<int> RandomRemovalOrder(int bits, uint64_t random_seed);
// Greedy planned removal of up to `max_removed` maps on the validation run; `scores` (optional)
// receives the validation success ratio after each removal.
std::vector<int> PlannedRemovalOrder(const BinaryMap& map, const RunSequence& validation,
                                     const LocalizationTaskOptions& options, int max_removed,
                                     std::vector<double>* scores = nullptr);
// The active mask after removing the first `removed` bits of `order`.
Code MaskAfterRemoval(int bits, const std::vector<int>& order, int removed);

}  // namespace slowmark::binary
