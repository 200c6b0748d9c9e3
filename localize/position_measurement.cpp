#include "localize/position_measurement.h"

#include <algorithm>
#include <cmath>

#include "core/geometry.h"
#include "core/options.h"

namespace slowmark {

void PositionLikelihoodOptions::Check() const {
  const char* o = "PositionLikelihoodOptions";
  CheckOption(outlier_share >= 0 && outlier_share < 1, o, "outlier_share", "must be in [0, 1)", outlier_share);
  CheckOption(outlier_area_m2 > 0, o, "outlier_area_m2", "must be > 0 m²", outlier_area_m2);
  CheckOption(sigma_scale > 0, o, "sigma_scale", "must be > 0", sigma_scale);
  CheckOption(min_sigma > 0, o, "min_sigma", "must be > 0 m", min_sigma);
  CheckOption(low_confidence_sigma_scale >= 1, o, "low_confidence_sigma_scale", "must be >= 1",
              low_confidence_sigma_scale);
}

double SigmaFromValidationMedian(double median_m, bool low_confidence, const PositionLikelihoodOptions& o) {
  const double rayleigh_median = std::sqrt(2 * std::log(2.0));
  const double sigma = std::max(o.min_sigma, o.sigma_scale * median_m / rayleigh_median);
  return low_confidence ? sigma * o.low_confidence_sigma_scale : sigma;
}

PositionLikelihood::PositionLikelihood(const PositionMeasurement& m, const PositionLikelihoodOptions& o)
    : x_(m.position_in_world.x()), y_(m.position_in_world.y()),
      inv_two_var_(1.0 / (2 * m.sigma * m.sigma)),
      gauss_((1 - o.outlier_share) / (2 * kPi * m.sigma * m.sigma)),
      floor_(o.outlier_share / o.outlier_area_m2),
      max_q_(floor_ > 0 ? std::min(700.0, std::log(gauss_ / floor_) + 30) : 700.0) {}

std::optional<MeasurementConsensus> AgreeingMeasurements(const std::vector<PositionMeasurement>& ms,
                                                         double agree_radius) {
  if (ms.empty()) return std::nullopt;
  const double r2 = agree_radius * agree_radius;
  auto agrees = [&](size_t a, size_t b) { return (ms[a].position_in_world - ms[b].position_in_world).squaredNorm() <= r2; };
  size_t best = 0;
  double best_precision = -1;
  for (size_t i = 0; i < ms.size(); ++i) {
    double precision = 0;
    for (size_t j = 0; j < ms.size(); ++j)
      if (agrees(i, j)) precision += 1 / (ms[j].sigma * ms[j].sigma);
    if (precision > best_precision) best_precision = precision, best = i;
  }
  MeasurementConsensus c;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (size_t j = 0; j < ms.size(); ++j) {
    if (!agrees(best, j)) continue;
    sum += ms[j].position_in_world / (ms[j].sigma * ms[j].sigma);
    ++c.members;
    if (j < 64) c.member_mask |= 1ULL << j;
  }
  c.measurement.position_in_world = sum / best_precision;
  c.measurement.sigma = 1 / std::sqrt(best_precision);
  return c;
}

}  // namespace slowmark
