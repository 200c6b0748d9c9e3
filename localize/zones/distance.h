// Distances between features of the zone recognizer (ICRA 2007 §IV-C).
//
//   χ²(a, b) = Σ_i (a_i − b_i)² / (a_i + b_i)   the paper's histogram distance (bins with
//                                               a_i + b_i = 0 add nothing); for histograms
//                                               that sum to 1 it lies in [0, 2]
//   L2²(a, b) = Σ_i (a_i − b_i)²                SIFT descriptors
//
// The word index (localize/zones/word_index.h) needs a metric (the triangle inequality prunes
// its tree), so it works on the square roots: √χ² is a metric on non-negative vectors (the
// square root of the triangular discrimination, Kafka, Österreicher & Vincze 1991; per bin
// |a − b| / √(a + b) is a metric on [0, ∞), and the ℓ2 combination of metrics is one), and √L2²
// is the Euclidean distance. The dictionaries' thresholds are stated in the paper's units
// (χ², and L2 itself) and converted once (MetricRadius).
//
// Both sums are computed in float with eight independent accumulators (vectorizable, no
// allocation) and, for the bounded forms, stop early once the sum exceeds the bound.
#pragma once

#include <string>

namespace slowmark::zones {

enum class Metric { kL2, kChiSquare };

// "l2" or "chi2" (model files, errors).
const char* MetricName(Metric metric);
// Parses MetricName's words; throws Error naming `where` otherwise.
Metric ParseMetric(const std::string& name, const std::string& where);

// χ²(a, b) over n bins; a and b must be non-negative.
float ChiSquare(const float* a, const float* b, int n);
// Σ (a_i − b_i)² over n values.
float SquaredL2(const float* a, const float* b, int n);
// The metric's "squared" sum: SquaredL2 for kL2, ChiSquare for kChiSquare.
float SquaredDistance(Metric metric, const float* a, const float* b, int n);
// As SquaredDistance, but may stop early and return any value > bound once the sum exceeds
// `bound` (the exact sum whenever it is <= bound).
float BoundedSquaredDistance(Metric metric, const float* a, const float* b, int n, float bound);
// The metric distance: √SquaredDistance.
float MetricDistance(Metric metric, const float* a, const float* b, int n);
// A dictionary threshold in the paper's units (χ² for kChiSquare, the L2 distance for kL2) as a
// radius of the metric (√χ², L2).
double MetricRadius(Metric metric, double threshold);

}  // namespace slowmark::zones
