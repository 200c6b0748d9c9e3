// The temporal filter (localize/temporal_filter.h) run over a recording's per-frame estimates:
// "landmark/<id>" and "fourier-sfa" rows become position measurements, the frames' odometry
// drives the motion, and each frame gets one "filtered" row (localize/estimates.h).
//
// A row's σ comes from its expected error (the median error of like views, localize/support.h)
// where it has one and options.likelihood.sigma_from_expected_error, else from its weight, which
// is 1 / the estimator's validation median error (localize/fusion.h WeightFromValidationError),
// through SigmaFromValidationMedian; a low-confidence row gets the larger σ. "fused" rows are not used (they repeat the landmarks)
// and neither are "prior" rows (the binary prior enters through its code likelihood instead).
// Online: the filtered row of frame k is computed from frames ≤ k only.
#pragma once

#include <optional>
#include <vector>

#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/temporal_filter.h"

namespace slowmark {

inline constexpr const char* kFilteredEstimator = "filtered";

// Runs the filter frame by frame. Not thread-safe; one per recording.
class EstimateFilter {
 public:
  explicit EstimateFilter(const TemporalFilterOptions& options, const binary::BinaryMap* map = nullptr);
  // The next frame: its record (frame id, odometry) and its estimate rows (any order; rows of
  // other frames are an error). Returns the "filtered" row, or nothing before the filter starts.
  std::optional<Estimate> Step(const FrameRecord& frame, const std::vector<Estimate>& rows,
                               std::optional<binary::Code> code = std::nullopt);

 private:
  TemporalFilter filter_;
  FilterFrame input_;  // reused: no allocation per frame
};

// Whether a row is a measurement of the filter ("landmark/<id>" or "fourier-sfa").
bool IsFilterMeasurement(const Estimate& row);

// The "filtered" rows of a whole recording from its estimate rows (rows of frames the
// recording lacks are ignored). Frame k's row depends on frames ≤ k only.
std::vector<Estimate> FilterEstimates(const Recording& recording, const std::vector<Estimate>& rows,
                                      const TemporalFilterOptions& options);

}  // namespace slowmark
