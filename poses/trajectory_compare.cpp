#include "poses/trajectory_compare.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "core/error.h"

namespace slowmark {

void TrajectoryCompareOptions::Check() const {
  if (!(max_time_difference >= 0)) throw UsageError("--max-dt must be >= 0 s");
}

namespace {

// Index of the reference pose nearest in time to t, within max_dt, or -1.
long Nearest(const std::vector<TumPose>& reference, double t, double max_dt) {
  const auto it = std::lower_bound(reference.begin(), reference.end(), t,
                                   [](const TumPose& p, double v) { return p.t < v; });
  long best = -1;
  double best_dt = max_dt;
  for (auto c : {it, it == reference.begin() ? it : it - 1}) {
    if (c == reference.end()) continue;
    const double dt = std::abs(c->t - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = long(c - reference.begin());
    }
  }
  return best;
}

}  // namespace

TrajectoryCompareReport CompareTrajectories(const std::vector<TumPose>& estimate,
                                            const std::vector<TumPose>& reference,
                                            const TrajectoryCompareOptions& options) {
  options.Check();
  TrajectoryCompareReport r;
  r.estimate_poses = estimate.size();
  r.reference_poses = reference.size();
  std::vector<bool> used(reference.size(), false);
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const long j = Nearest(reference, estimate[i].t, options.max_time_difference);
    if (j < 0 || used[j]) continue;
    used[j] = true;
    pairs.push_back({i, size_t(j)});
  }
  r.associated = pairs.size();
  const size_t needed = options.align == TrajectoryCompareOptions::Align::kSimilarity ? 3 : 2;
  if (pairs.size() < needed)
    throw Error("only " + std::to_string(pairs.size()) +
                " poses associate in time (within " + std::to_string(options.max_time_difference) +
                " s); at least " + std::to_string(needed) + " are needed");
  Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    src.col(k) = estimate[pairs[k].first].position;
    dst.col(k) = reference[pairs[k].second].position;
  }
  if (options.align != TrajectoryCompareOptions::Align::kNone)
    r.alignment = Umeyama(src, dst, options.align == TrajectoryCompareOptions::Align::kSimilarity);
  r.errors = AlignmentResiduals(r.alignment, src, dst);
  std::vector<double> sorted = r.errors;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  r.median_error = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  double sum = 0, sum2 = 0;
  for (double e : sorted) { sum += e; sum2 += e * e; }
  r.mean_error = sum / n;
  r.rmse = std::sqrt(sum2 / n);
  r.max_error = sorted.back();
  return r;
}

void TrajectoryCompareReport::Print(std::ostream& out) const {
  out << associated << " of " << estimate_poses << " poses associated with the reference ("
      << reference_poses << " poses); alignment scale " << alignment.scale << "\n";
  out << "position error: median " << median_error << ", mean " << mean_error << ", rmse " << rmse
      << ", max " << max_error << " (reference units, m)\n";
}

}  // namespace slowmark
