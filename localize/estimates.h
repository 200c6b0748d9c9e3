// estimates.csv: what `slowmark localize` writes and `evaluate` / `report` read (docs/localize.md).
//
// Header: frame,estimator,x,y,weight,support,low_confidence[,yaw,sigma[,expected_error]]
//   estimator       "fused" (the robust weighted average of the landmarks seen in the frame,
//                   localize/fusion.h), "landmark/<id>" (one landmark's SFA estimate),
//                   "fourier-sfa" (whole-panorama baseline), "prior" (binary-code prior) or
//                   "filtered" (the temporal filter, localize/filtered_estimates.h)
//   x, y            estimated robot position in the world frame, metres
//   weight          the estimate's fusion weight (1 / validation error, 1/m); 1 for fused rows
//   support         landmark rows: how like the mapping views the view is (localize/support.h:
//                   1 / the distance ratio; >= 1 as near as the reference held-out view, near 0
//                   unlike every mapping view); fused rows: the share of the fused weight from
//                   supported landmarks that agree, 0..1; empty where not measured
//   low_confidence  1 when the estimate lacks support (landmark rows: support.h's rule; fused
//                   rows: no supported landmark, or the supported ones disagree; filtered rows:
//                   the particles' spread exceeds TemporalFilterOptions::max_confident_sigma), else 0
//   yaw             robot heading in the world frame, rad (filtered rows; empty elsewhere)
//   sigma           the estimate's spread, m: RMS distance of the filter's particles to (x, y)
//                   (filtered rows; empty elsewhere)
//   expected_error  landmark rows: the error one may expect of this estimate, m: the median
//                   held-out error of mapping views as like the mapping views as this one
//                   (localize/support.h, ErrorCalibration); empty elsewhere
// The yaw, sigma and expected_error columns are written only when some row has one of them
// (expected_error: a model with support calibration; yaw and sigma: a run with the filter), so a
// file without them keeps the seven-column header; files with nine columns (yaw, sigma) are read too.
// Rows are ordered by frame, then estimator. A frame where no landmark is seen has no fused row.
// Files with the older header frame,estimator,x,y,weight are read with empty support and
// low_confidence 0.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace slowmark {

struct Estimate {
  Estimate() = default;
  Estimate(long frame_, std::string estimator_, double x_, double y_, double weight_,
           std::optional<double> support_ = std::nullopt, bool low_confidence_ = false)
      : frame(frame_), estimator(std::move(estimator_)), x(x_), y(y_), weight(weight_), support(support_),
        low_confidence(low_confidence_) {}
  long frame = 0;
  std::string estimator;
  double x = 0, y = 0;  // m
  double weight = 1;    // 1/m
  std::optional<double> support;  // see the header comment; empty: not measured
  bool low_confidence = false;
  std::optional<double> yaw;      // rad, world frame (filtered rows)
  std::optional<double> sigma;    // m, the spread of the estimate (filtered rows)
  std::optional<double> expected_error_m;  // m, landmark rows of a calibrated model (see above)
};

std::string EstimatesCsv(const std::vector<Estimate>& rows);
void WriteEstimates(const std::filesystem::path& file, const std::vector<Estimate>& rows);  // atomic
// Throws Error naming file, line and field on bad input: unknown estimator names, a negative
// frame, x or y beyond +-1e4 m (core/limits.h), a weight outside 0..1e9, and a second row of
// the same (frame, estimator).
std::vector<Estimate> ReadEstimates(const std::filesystem::path& file);
// The rows of several estimates.csv files, in order (e.g. a landmark-sfa and a fourier-sfa run).
std::vector<Estimate> ReadEstimateFiles(const std::vector<std::string>& files);
// Throws Error (naming `file`) when two rows have the same frame and estimator: the check for
// estimates merged from several files (the same file given twice would count every frame
// twice: a coverage of 200 %). Evaluate and ComputeScaling call it first.
void CheckUniqueEstimates(const std::vector<Estimate>& rows, const std::string& file);

std::string LandmarkEstimatorName(int landmark_id);  // "landmark/<id>"

}  // namespace slowmark
