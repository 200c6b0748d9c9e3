#include "localize/scaling.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/options.h"
#include "localize/evaluation.h"
#include "localize/fusion.h"

namespace slowmark {
namespace {

struct FrameRows {
  Eigen::Vector2d truth = Eigen::Vector2d::Zero();
  std::vector<LandmarkEstimate> landmarks;  // LandmarkEstimate::landmark = index into the id list
};

std::map<long, Eigen::Vector2d> TruthByFrame(const Recording& recording) {
  std::map<long, Eigen::Vector2d> truth;
  for (const FrameRecord& f : recording.frames) {
    if (!f.truth) throw Error((recording.dir / "frames.csv").string() + ": frame " + std::to_string(f.frame) +
                              " has no truth pose: the scaling experiment needs x, y for every frame");
    truth[f.frame] = {f.truth->x, f.truth->y};
  }
  return truth;
}

// Groups the landmark rows by frame; fills `ids` with the landmark ids, ascending.
std::vector<FrameRows> GroupLandmarkRows(const Recording& recording, const std::vector<Estimate>& estimates,
                                         const std::string& file, std::vector<int>* ids) {
  const std::map<long, Eigen::Vector2d> truth = TruthByFrame(recording);
  for (const Estimate& e : estimates)
    if (e.estimator.rfind("landmark/", 0) == 0) ids->push_back(std::stoi(e.estimator.substr(9)));
  std::sort(ids->begin(), ids->end());
  ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
  if (ids->empty()) throw Error(file + ": no landmark/<id> rows: the scaling experiment needs per-landmark estimates");
  std::map<long, FrameRows> by_frame;
  for (size_t i = 0; i < estimates.size(); ++i) {
    const Estimate& e = estimates[i];
    const auto t = truth.find(e.frame);
    if (t == truth.end())
      ThrowAt(file, long(i) + 2, "frame", "frame " + std::to_string(e.frame) + " is not in " + recording.dir.string());
    if (e.estimator.rfind("landmark/", 0) != 0) continue;
    const int index = int(std::lower_bound(ids->begin(), ids->end(), std::stoi(e.estimator.substr(9))) - ids->begin());
    FrameRows& f = by_frame[e.frame];
    f.truth = t->second;
    f.landmarks.push_back({index, {e.x, e.y}, e.weight, true});
  }
  std::vector<FrameRows> out;
  for (auto& [frame, rows] : by_frame) out.push_back(std::move(rows));
  return out;
}

// Median fused error and coverage when only the landmarks with `used[index]` are kept.
std::pair<double, double> FusedWith(const std::vector<FrameRows>& frames, const std::vector<char>& used,
                                    long recording_frames) {
  std::vector<double> errors;
  std::vector<LandmarkEstimate> kept;
  for (const FrameRows& f : frames) {
    kept.clear();
    for (const LandmarkEstimate& e : f.landmarks)
      if (used[size_t(e.landmark)]) kept.push_back(e);
    if (const auto p = FuseWeighted(kept)) errors.push_back((*p - f.truth).norm());
  }
  const double coverage = recording_frames ? double(errors.size()) / recording_frames : 0;
  return {errors.empty() ? std::nan("") : Percentile(errors, 0.5), coverage};
}
}  // namespace

void ScalingOptions::Check() const {
  CheckOption(permutations >= 1 && permutations <= kMaxPermutations, "ScalingOptions", "permutations",
              "must be 1..100000", permutations);
}

ScalingCurve ComputeScaling(const Recording& recording, const std::vector<Estimate>& estimates,
                            const ScalingOptions& options, const std::string& file) {
  options.Check();
  CheckUniqueEstimates(estimates, file);
  ScalingCurve curve;
  const std::vector<FrameRows> frames = GroupLandmarkRows(recording, estimates, file, &curve.landmark_ids);
  const size_t n = curve.landmark_ids.size();
  const long total = long(recording.frames.size());
  std::vector<std::vector<double>> medians(n), coverages(n);
  std::mt19937_64 rng(options.seed);
  std::vector<int> order(n);
  for (int p = 0; p < options.permutations; ++p) {
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<char> used(n, 0);
    for (size_t k = 0; k < n; ++k) {
      used[size_t(order[k])] = 1;
      const auto [median, coverage] = FusedWith(frames, used, total);
      if (!std::isnan(median)) medians[k].push_back(median);  // a landmark never seen adds nothing
      coverages[k].push_back(coverage);
    }
  }
  for (size_t k = 0; k < n; ++k) {
    ScalingPoint point;
    point.landmarks = int(k + 1);
    point.median_m = Percentile(medians[k], 0.5);
    point.p25_m = Percentile(medians[k], 0.25);
    point.p75_m = Percentile(medians[k], 0.75);
    point.coverage = std::accumulate(coverages[k].begin(), coverages[k].end(), 0.0) / coverages[k].size();
    curve.points.push_back(point);
  }
  return curve;
}

nlohmann::json ScalingJson(const ScalingCurve& curve, const ScalingOptions& options) {
  nlohmann::json j;
  j["permutations"] = options.permutations;
  j["seed"] = options.seed;
  j["landmarks"] = curve.landmark_ids;
  j["points"] = nlohmann::json::array();
  for (const ScalingPoint& p : curve.points)
    j["points"].push_back({{"landmarks", p.landmarks}, {"median_m", p.median_m}, {"p25_m", p.p25_m},
                           {"p75_m", p.p75_m}, {"coverage", p.coverage}});
  return j;
}

std::string ScalingMarkdown(const ScalingCurve& curve) {
  std::string md = "| landmarks | median error | 25-75 % over permutations | frames with an estimate |\n"
                   "|---|---|---|---|\n";
  for (const ScalingPoint& p : curve.points)
    md += "| " + std::to_string(p.landmarks) + " | " + FormatFixed(p.median_m, 2) + " m | " + FormatFixed(p.p25_m, 2) +
          "-" + FormatFixed(p.p75_m, 2) + " m | " + FormatFixed(100 * p.coverage, 0) + " % |\n";
  return md;
}

}  // namespace slowmark
