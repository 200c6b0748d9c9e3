#include "localize/zones/distance.h"

#include <cmath>

#include "core/error.h"

namespace slowmark::zones {
namespace {

constexpr int kLanes = 8;  // independent accumulators: the compiler keeps them in SIMD registers

inline float ChiTerm(float a, float b) {
  const float s = a + b, d = a - b;
  return s > 0.f ? d * d / s : 0.f;
}
inline float L2Term(float a, float b) {
  const float d = a - b;
  return d * d;
}

// Σ term(a_i, b_i), in blocks of kLanes; after every `check` values the partial sum is compared
// with `bound` (check = 0: never).
template <float (*Term)(float, float)>
float Sum(const float* a, const float* b, int n, float bound, int check) {
  float acc[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  int next_check = check > 0 ? check : n + 1;
  for (; i + kLanes <= n; i += kLanes) {
    for (int l = 0; l < kLanes; ++l) acc[l] += Term(a[i + l], b[i + l]);
    if (i + kLanes >= next_check) {
      float partial = 0;
      for (int l = 0; l < kLanes; ++l) partial += acc[l];
      if (partial > bound) return partial;
      next_check += check;
    }
  }
  float total = 0;
  for (int l = 0; l < kLanes; ++l) total += acc[l];
  for (; i < n; ++i) total += Term(a[i], b[i]);
  return total;
}

}  // namespace

const char* MetricName(Metric metric) { return metric == Metric::kL2 ? "l2" : "chi2"; }

Metric ParseMetric(const std::string& name, const std::string& where) {
  if (name == "l2") return Metric::kL2;
  if (name == "chi2") return Metric::kChiSquare;
  throw Error(where + ": must be \"l2\" or \"chi2\" (got \"" + name + "\")");
}

float ChiSquare(const float* a, const float* b, int n) { return Sum<ChiTerm>(a, b, n, 0, 0); }
float SquaredL2(const float* a, const float* b, int n) { return Sum<L2Term>(a, b, n, 0, 0); }

float SquaredDistance(Metric metric, const float* a, const float* b, int n) {
  return metric == Metric::kL2 ? SquaredL2(a, b, n) : ChiSquare(a, b, n);
}

float BoundedSquaredDistance(Metric metric, const float* a, const float* b, int n, float bound) {
  constexpr int kCheck = 32;  // values between two comparisons with the bound
  return metric == Metric::kL2 ? Sum<L2Term>(a, b, n, bound, kCheck) : Sum<ChiTerm>(a, b, n, bound, kCheck);
}

float MetricDistance(Metric metric, const float* a, const float* b, int n) {
  return std::sqrt(SquaredDistance(metric, a, b, n));
}

double MetricRadius(Metric metric, double threshold) {
  return metric == Metric::kL2 ? threshold : std::sqrt(threshold);
}

}  // namespace slowmark::zones
