#include "localize/evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/csv.h"
#include "core/error.h"

namespace slowmark {
namespace {

int Rank(const std::string& name) {
  if (name == "fused") return 0;
  if (name.rfind("landmark/", 0) == 0) return 1;
  if (name == "prior") return 2;
  return 3;
}

bool EstimatorLess(const std::string& a, const std::string& b) {
  if (Rank(a) != Rank(b)) return Rank(a) < Rank(b);
  if (Rank(a) == 1) return std::stoi(a.substr(9)) < std::stoi(b.substr(9));
  return a < b;
}

std::string Metres(double v) { return FormatFixed(v, 2) + " m"; }
std::string Percent(double v) { return FormatFixed(100 * v, 0) + " %"; }
}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = size_t(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - lo);
}

const EstimatorMetrics* Metrics::Find(const std::string& estimator) const {
  for (const EstimatorMetrics& m : estimators)
    if (m.estimator == estimator) return &m;
  return nullptr;
}

Metrics Evaluate(const Recording& recording, const std::vector<Estimate>& estimates, const std::string& file) {
  CheckUniqueEstimates(estimates, file);
  std::map<long, Pose2> truth;
  for (const FrameRecord& f : recording.frames) {
    if (!f.truth) throw Error((recording.dir / "frames.csv").string() + ": frame " + std::to_string(f.frame) +
                              " has no truth pose: evaluation needs x, y for every frame");
    truth[f.frame] = *f.truth;
  }
  std::map<std::string, EstimatorMetrics, bool (*)(const std::string&, const std::string&)> by(EstimatorLess);
  for (size_t i = 0; i < estimates.size(); ++i) {
    const Estimate& e = estimates[i];
    const auto t = truth.find(e.frame);
    if (t == truth.end())
      ThrowAt(file, long(i) + 2, "frame", "frame " + std::to_string(e.frame) + " is not in " + recording.dir.string());
    EstimatorMetrics& m = by[e.estimator];
    m.estimator = e.estimator;
    m.errors.push_back(std::hypot(e.x - t->second.x, e.y - t->second.y));
    m.error_frames.push_back(e.frame);
    m.low_confidence.push_back(e.low_confidence);
  }
  Metrics out;
  out.recording_frames = long(recording.frames.size());
  for (auto& [name, m] : by) {
    m.frames = long(m.errors.size());
    m.detection_rate = out.recording_frames ? double(m.frames) / out.recording_frames : 0;
    m.median = Percentile(m.errors, 0.5);
    m.mean = m.errors.empty() ? 0 : std::accumulate(m.errors.begin(), m.errors.end(), 0.0) / m.errors.size();
    m.p90 = Percentile(m.errors, 0.9);
    std::vector<double> confident;
    for (size_t i = 0; i < m.errors.size(); ++i)
      if (!m.low_confidence[i]) confident.push_back(m.errors[i]);
    m.confident_frames = long(confident.size());
    m.confident_rate = out.recording_frames ? double(m.confident_frames) / out.recording_frames : 0;
    m.confident_median = Percentile(confident, 0.5);
    m.confident_mean = confident.empty() ? 0 : std::accumulate(confident.begin(), confident.end(), 0.0) / confident.size();
    m.confident_p90 = Percentile(confident, 0.9);
    if (name == "fused") {
      out.coverage = m.detection_rate;
      out.confident_coverage = m.confident_rate;
    }
    out.estimators.push_back(m);
  }
  return out;
}

nlohmann::json MetricsJson(const Metrics& metrics) {
  nlohmann::json j;
  j["recording_frames"] = metrics.recording_frames;
  j["coverage"] = metrics.coverage;
  j["confident_coverage"] = metrics.confident_coverage;
  for (const EstimatorMetrics& m : metrics.estimators)
    j["estimators"].push_back({{"estimator", m.estimator}, {"frames", m.frames}, {"detection_rate", m.detection_rate},
                               {"median_m", m.median}, {"mean_m", m.mean}, {"p90_m", m.p90},
                               {"confident", {{"frames", m.confident_frames}, {"detection_rate", m.confident_rate},
                                              {"median_m", m.confident_median}, {"mean_m", m.confident_mean},
                                              {"p90_m", m.confident_p90}}}});
  return j;
}

std::string MetricsMarkdown(const Metrics& metrics) {
  std::string head = "|", rule = "|", row = "|";
  auto add = [&](const std::string& h, const std::string& v) {
    head += " " + h + " |";
    rule += "---|";
    row += " " + v + " |";
  };
  for (const EstimatorMetrics& m : metrics.estimators)
    if (Rank(m.estimator) == 1) add("Id_" + m.estimator.substr(9), Metres(m.median) + " [" + Percent(m.detection_rate) + "]");
  if (const EstimatorMetrics* f = metrics.Find("fused")) {
    add("Combined", Metres(f->median));
    add("%", FormatFixed(100 * metrics.coverage, 0));
  }
  for (const EstimatorMetrics& m : metrics.estimators)
    if (Rank(m.estimator) >= 2) add(m.estimator == "fourier-sfa" ? "Fourier-SFA" : m.estimator == "filtered" ? "Filtered" : m.estimator,
                                    Metres(m.median) + " [" + Percent(m.detection_rate) + "]");
  std::string detail =
      "\n| estimator | frames | detection | median | mean | p90 | without low-confidence rows: frames | median | p90 |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const EstimatorMetrics& m : metrics.estimators)
    detail += "| " + m.estimator + " | " + std::to_string(m.frames) + " | " + Percent(m.detection_rate) + " | " +
              Metres(m.median) + " | " + Metres(m.mean) + " | " + Metres(m.p90) + " | " +
              std::to_string(m.confident_frames) + " (" + Percent(m.confident_rate) + ") | " +
              Metres(m.confident_median) + " | " + Metres(m.confident_p90) + " |\n";
  return head + "\n" + rule + "\n" + row + "\n" + detail;
}

}  // namespace slowmark
