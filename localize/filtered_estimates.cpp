#include "localize/filtered_estimates.h"

#include <map>

#include "core/error.h"
#include "localize/fusion.h"

namespace slowmark {

bool IsFilterMeasurement(const Estimate& row) {
  return row.estimator == "fourier-sfa" || row.estimator.rfind("landmark/", 0) == 0;
}

EstimateFilter::EstimateFilter(const TemporalFilterOptions& options, const binary::BinaryMap* map)
    : filter_(options, map) {
  input_.measurements.reserve(64);
}

std::optional<Estimate> EstimateFilter::Step(const FrameRecord& frame, const std::vector<Estimate>& rows,
                                             std::optional<binary::Code> code) {
  input_.odometry = frame.odom;
  input_.code = code;
  input_.measurements.clear();
  for (const Estimate& r : rows) {
    SLOWMARK_CHECK(r.frame == frame.frame) << "EstimateFilter: a row of frame " << r.frame << " given for frame "
                                           << frame.frame;
    if (!IsFilterMeasurement(r) || !(r.weight > 0)) continue;
    const PositionLikelihoodOptions& lo = filter_.options().likelihood;
    const double median = lo.sigma_from_expected_error && r.expected_error_m ? *r.expected_error_m : 1.0 / r.weight;
    const double sigma = SigmaFromValidationMedian(median, r.low_confidence, lo);
    input_.measurements.push_back({Eigen::Vector2d(r.x, r.y), sigma, !r.low_confidence});
  }
  const std::optional<FilteredPose> pose = filter_.Step(input_);
  if (!pose) return std::nullopt;
  Estimate e(frame.frame, kFilteredEstimator, pose->robot_in_world.x, pose->robot_in_world.y, 1.0, std::nullopt,
             pose->low_confidence);
  e.yaw = pose->robot_in_world.yaw;
  e.sigma = pose->sigma;
  return e;
}

std::vector<Estimate> FilterEstimates(const Recording& recording, const std::vector<Estimate>& rows,
                                      const TemporalFilterOptions& options) {
  std::map<long, std::vector<Estimate>> by_frame;
  for (const Estimate& r : rows)
    if (IsFilterMeasurement(r)) by_frame[r.frame].push_back(r);
  EstimateFilter filter(options);
  const std::vector<Estimate> none;
  std::vector<Estimate> out;
  for (const FrameRecord& f : recording.frames) {
    const auto it = by_frame.find(f.frame);
    if (const auto e = filter.Step(f, it == by_frame.end() ? none : it->second)) out.push_back(*e);
  }
  return out;
}

}  // namespace slowmark
