// The scaling experiment (ICIAP §4.3, Fig. 4): how the fused error falls as landmarks are added.
//
// Input: one localization run (estimates.csv) with N landmark estimators, e.g. N = 10 random
// regions around one anchor (`slowmark landmarks define --random 10`). For each of
// `permutations` random orders of the N landmarks and each k = 1..N, the frames are re-fused
// from the first k landmarks of the order only (FuseWeighted, weights from the rows' weight
// column = 1 / validation error, no prior), and the median Euclidean error over the frames that
// have at least one of those k landmarks is taken. Per k the result is the median over the
// permutations of those medians, with their 25th and 75th percentiles, and the mean share of
// frames that get an estimate. Frames with no estimate are left out of the error, as in the
// paper's tables, and counted in `coverage`.
//
// scaling.json (read by `slowmark report --scaling`):
//   {"permutations": P, "seed": S, "landmarks": [ids],
//    "points": [{"landmarks": k, "median_m": .., "p25_m": .., "p75_m": .., "coverage": ..}, ...]}
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/recording.h"
#include "localize/estimates.h"

namespace slowmark {

struct ScalingOptions {
  int permutations = 50;  // random landmark orders, 1..100000 (kMaxPermutations)
  uint64_t seed = 1;      // of the permutations
  void Check() const;
};

struct ScalingPoint {
  int landmarks = 0;           // k
  double median_m = 0;         // median over permutations of the fused median error, m
  double p25_m = 0, p75_m = 0; // spread over permutations, m
  double coverage = 0;         // mean share of frames with at least one of the k landmarks
};

struct ScalingCurve {
  std::vector<int> landmark_ids;  // the N landmarks found in the estimates
  std::vector<ScalingPoint> points;  // k = 1..N
};

// Throws Error when the estimates hold no landmark rows, or name a frame the recording does not
// have (the message names estimates_file and the row's line), or the recording lacks truth.
ScalingCurve ComputeScaling(const Recording& recording, const std::vector<Estimate>& estimates,
                            const ScalingOptions& options = {},
                            const std::string& estimates_file = "estimates.csv");

nlohmann::json ScalingJson(const ScalingCurve& curve, const ScalingOptions& options);
std::string ScalingMarkdown(const ScalingCurve& curve);

}  // namespace slowmark
