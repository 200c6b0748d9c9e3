// Fusion of per-landmark position estimates (ICIAP §3.3: "we combine the estimates of the
// individual landmarks by a weighted average, with weights from each landmark's validation
// error"): weight_i = 1 / validation_error_i, fused = Σ w_i p_i / Σ w_i over the landmarks seen
// in the frame. A frame where no landmark is seen has no fused estimate (std::nullopt).
//
// Optional gating (the binary-code prior, ICRA 2010 / issue 6): estimates farther than
// `gate_radius` metres from a prior position are dropped before averaging; when all are dropped
// or none was seen, the prior itself fills the frame if `fill_from_prior` is set. With
// `prior_weight` > 0 the prior also takes part in the average with that weight (1/m, like the
// landmarks' 1 / validation error; the localizer gives it 1 / the particles' spread).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace slowmark {

struct LandmarkEstimate {
  int landmark = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, world
  double weight = 1;                                   // 1/m
};

struct FusionOptions {
  double gate_radius = 0;       // m; 0 = no gating
  bool fill_from_prior = false; // use the prior where no landmark survives
  double prior_weight = 0;      // 1/m; > 0: the prior is averaged in with this weight
  void Check() const;
};

std::optional<Eigen::Vector2d> FuseWeighted(const std::vector<LandmarkEstimate>& estimates,
                                            const std::optional<Eigen::Vector2d>& prior = std::nullopt,
                                            const FusionOptions& options = {});

// The fusion weight of a landmark: 1 / its validation error (m), guarded against 0.
double WeightFromValidationError(double validation_error);

}  // namespace slowmark
