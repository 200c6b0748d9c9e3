// estimates.csv: what `slowmark localize` writes and `evaluate` / `report` read (docs/localize.md).
//
// Header: frame,estimator,x,y,weight
//   estimator  "fused" (the weighted average of the landmarks seen in the frame),
//              "landmark/<id>" (one landmark's SFA estimate), "fourier-sfa" (whole-panorama
//              baseline) or "prior" (binary-code prior)
//   x, y       estimated robot position in the world frame, metres
//   weight     the estimate's fusion weight (1 / validation error, 1/m); 1 for fused rows
// Rows are ordered by frame, then estimator. A frame where no landmark is seen has no fused row.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace slowmark {

struct Estimate {
  long frame = 0;
  std::string estimator;
  double x = 0, y = 0;  // m
  double weight = 1;    // 1/m
};

std::string EstimatesCsv(const std::vector<Estimate>& rows);
void WriteEstimates(const std::filesystem::path& file, const std::vector<Estimate>& rows);  // atomic
// Throws Error naming file, line and field on bad input (unknown estimator names included).
std::vector<Estimate> ReadEstimates(const std::filesystem::path& file);

std::string LandmarkEstimatorName(int landmark_id);  // "landmark/<id>"

}  // namespace slowmark
