// Position measurements of the temporal filter (localize/temporal_filter.h) and their robust
// likelihood: a per-landmark SFA estimate or the Fourier-SFA estimate of the robot's (x, y).
//
// Likelihood of a particle at distance d (m) from a measurement with standard deviation σ (m,
// per axis): a 2D Gaussian mixed with a uniform floor for outliers,
//   p(z | x) = (1 − ε) · exp(−d² / 2σ²) / (2πσ²) + ε / A,
// ε = outlier_share and A = outlier_area_m2 (the area an outlier may land in). Far from every
// particle the floor dominates, so one wild estimate cannot drag the filter (Thrun et al.,
// Probabilistic Robotics §6.3, the mixture of a hit model and a random-measurement model).
//
// σ comes from the estimate's expected error (the median error of views like its view,
// localize/support.h), or from its landmark's validation error where it has none: the median radial error of a 2D Gaussian with
// σ per axis is σ·sqrt(2 ln 2) ≈ 1.177 σ (the Rayleigh median), so σ = median / 1.177, times
// sigma_scale and at least min_sigma; low-confidence estimates (localize/support.h) get
// low_confidence_sigma_scale times that.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

namespace slowmark {

struct PositionMeasurement {
  Eigen::Vector2d position_in_world = Eigen::Vector2d::Zero();  // m
  double sigma = 1;                                              // m, per axis
  bool supported = true;  // not low-confidence (localize/support.h): may start a sensor reset
};

struct PositionLikelihoodOptions {
  double outlier_share = 0.2;      // ε, share of estimates that are outliers, in [0, 1)
  double outlier_area_m2 = 400;    // A, m², where an outlier may land (about the lawn)
  double sigma_scale = 1.0;        // σ multiplier on the validation-derived σ
  double min_sigma = 0.1;          // m
  double low_confidence_sigma_scale = 2.0;  // σ multiplier for low-confidence estimates, >= 1
  // σ from the estimate's own expected error (the calibrated median error of like views,
  // localize/support.h) where it has one, instead of its estimator's validation median.
  bool sigma_from_expected_error = true;
  void Check() const;
};

// σ (m) of a measurement from its estimator's validation median error (m).
double SigmaFromValidationMedian(double median_m, bool low_confidence, const PositionLikelihoodOptions& options);

// The robust likelihood of one measurement, with its constants computed once.
class PositionLikelihood {
 public:
  PositionLikelihood(const PositionMeasurement& m, const PositionLikelihoodOptions& options);
  // p(z | particle at (x, y)), 1/m².
  double operator()(double x, double y) const {
    const double dx = x - x_, dy = y - y_, q = (dx * dx + dy * dy) * inv_two_var_;
    return q > max_q_ ? floor_ : gauss_ * std::exp(-q) + floor_;
  }
  double peak() const { return gauss_ + floor_; }  // the likelihood at the measurement itself

 private:
  double x_, y_, inv_two_var_, gauss_, floor_;
  double max_q_;  // beyond it the Gaussian term is below 1e-13 of the floor (or exp underflows)
};

// The measurements that agree: the group, within agree_radius (m) of one of them, with the
// largest summed precision Σ 1/σ². Its position is the precision-weighted mean and its σ is
// 1 / sqrt(Σ 1/σ²). Empty when there are no measurements.
struct MeasurementConsensus {
  PositionMeasurement measurement;
  int members = 0;
  unsigned long long member_mask = 0;  // bit i: measurement i belongs (first 64)
};
std::optional<MeasurementConsensus> AgreeingMeasurements(const std::vector<PositionMeasurement>& measurements,
                                                         double agree_radius);

}  // namespace slowmark
