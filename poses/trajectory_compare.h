// Compares two TUM trajectories after a similarity alignment (as evo's APE with -s does):
// used to check COLMAP's 3D camera poses against a metric reference, for photo sets that are
// not a ground robot's (issue 23 §4, Strecha's photos).
//
// Poses are associated by time stamp (|Δt| <= max_time_difference, nearest first, each
// reference pose used once). The estimate is aligned to the reference by Umeyama's
// similarity over all associated positions (or rigidly, or not at all), and the position
// errors are reported in the reference's units (m).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <vector>

#include "poses/similarity.h"
#include "poses/tum.h"

namespace slowmark {

struct TrajectoryCompareOptions {
  enum class Align { kSimilarity, kRigid, kNone } align = Align::kSimilarity;
  double max_time_difference = 0.01;  // s
  void Check() const;                 // throws UsageError
};

struct TrajectoryCompareReport {
  size_t estimate_poses = 0, reference_poses = 0, associated = 0;
  Similarity3 alignment;              // estimate -> reference
  double median_error = 0, mean_error = 0, rmse = 0, max_error = 0;  // reference units
  std::vector<double> errors;         // per associated pose, in estimate order
  void Print(std::ostream& out) const;
};

// Throws Error when fewer than 3 poses associate (2 for a rigid fit).
TrajectoryCompareReport CompareTrajectories(const std::vector<TumPose>& estimate,
                                            const std::vector<TumPose>& reference,
                                            const TrajectoryCompareOptions& options = {});

}  // namespace slowmark
