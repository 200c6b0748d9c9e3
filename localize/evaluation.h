// Evaluation of position estimates against a recording's truth: the columns of the ICIAP
// paper's Tables 1-3 (median Euclidean error per landmark with its detection rate, the
// combined error, the share of frames with at least one landmark, the baselines).
//
// For every estimator in estimates.csv: the Euclidean errors (m) of its rows against the truth
// pose of the same frame, their median, mean and 90th percentile, and its detection rate = the
// share of the recording's frames that have a row of that estimator. "coverage" is the
// detection rate of "fused": the share of frames in which at least one landmark was seen.
// Every figure is also given over the rows not flagged low-confidence (estimates.csv's
// low_confidence column, localize/support.h): `confident`, and `confident_coverage` for fused.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/recording.h"
#include "localize/estimates.h"

namespace slowmark {

struct EstimatorMetrics {
  std::string estimator;
  long frames = 0;            // frames with an estimate
  double detection_rate = 0;  // frames / recording frames
  double median = 0, mean = 0, p90 = 0;  // m
  std::vector<double> errors;            // m, per estimate, in row order
  std::vector<long> error_frames;        // the frame of each error
  std::vector<bool> low_confidence;      // the flag of each error's row
  // The same figures over the rows not flagged low-confidence.
  long confident_frames = 0;
  double confident_rate = 0;             // confident frames / recording frames
  double confident_median = 0, confident_mean = 0, confident_p90 = 0;  // m
};

struct Metrics {
  long recording_frames = 0;
  double coverage = 0;                       // share of frames with a fused estimate
  double confident_coverage = 0;             // share of frames with a fused estimate not flagged low-confidence
  std::vector<EstimatorMetrics> estimators;  // fused first, then landmarks by id, then baselines
  const EstimatorMetrics* Find(const std::string& estimator) const;
};

// Throws Error when the recording has frames without truth, an estimate names a frame the
// recording does not have (the message names estimates_file and the row's line), or two rows
// have the same frame and estimator (CheckUniqueEstimates).
Metrics Evaluate(const Recording& recording, const std::vector<Estimate>& estimates,
                 const std::string& estimates_file = "estimates.csv");

nlohmann::json MetricsJson(const Metrics& metrics);
// A markdown table in the layout of ICIAP Table 1: one column per landmark ("0.35 m [97 %]"),
// combined, %, and the baselines present.
std::string MetricsMarkdown(const Metrics& metrics);

double Percentile(std::vector<double> values, double q);  // q in [0, 1], linear interpolation

}  // namespace slowmark
