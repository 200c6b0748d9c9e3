// `slowmark report`: PNG plots and a readable markdown summary of a localization run.
//
//   trajectory.png     truth (grey) and estimates (fused in red, lines to their truth) drawn over
//                      the garden's top-down map when the recording has one (simulated:
//                      scene.json + map.png), else on metric axes
//   error_cdf.png      the error CDF of every estimator
//   error_heatmap.png  median fused error per 1 m cell over the garden
//   scaling.png        median error against the number of landmarks (when a scaling.json from
//                      the scaling experiment is given)
//   report.md          the metrics table (ICIAP Table 1 layout) and links to the plots
// Everything is written atomically into the output folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/evaluation.h"

namespace slowmark {

struct ReportOptions {
  std::filesystem::path scaling_json;  // optional: results of the scaling experiment
  double heatmap_cell = 1.0;           // m
  void Check() const;
};

// Returns the files written.
std::vector<std::filesystem::path> WriteReport(const Recording& recording, const std::vector<Estimate>& estimates,
                                               const std::filesystem::path& out, const ReportOptions& options = {});

}  // namespace slowmark
