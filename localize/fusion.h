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
  LandmarkEstimate() = default;
  LandmarkEstimate(int landmark_, const Eigen::Vector2d& position_, double weight_, bool supported_ = true,
                   double expected_error_m_ = 0)
      : landmark(landmark_),
        position(position_),
        weight(weight_),
        supported(supported_),
        expected_error_m(expected_error_m_) {}
  int landmark = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, world
  double weight = 1;                                   // 1/m
  bool supported = true;   // the view is like the mapping views (localize/support.h)
  // m: the error to expect from this estimate (localize/support.h); 0 = unknown, 1 / weight.
  double expected_error_m = 0;
  double Precision() const { return expected_error_m > 0 ? 1.0 / expected_error_m : weight; }
};

struct FusionOptions {
  double gate_radius = 0;       // m; 0 = no gating
  bool fill_from_prior = false; // use the prior where no landmark survives
  double prior_weight = 0;      // 1/m; > 0: the prior is averaged in with this weight
  // Fuse (the robust combination) only:
  double consensus_scale_m = 1.0;  // m: Cauchy scale c of the consensus weights 1 / (1 + (r / c)^2)
  double agree_m = 1.5;            // m: an estimate this close to the consensus agrees with it
  double min_agreement = 0.6;      // share of the supported weight that must agree, else low-confidence
  // m: the fused row is low-confidence when 1 / Σ 1 / (the agreeing supported estimates'
  // expected errors; 1 / weight where unknown) exceeds this. An estimate expected 2 m off never
  // decides alone (docs/design.md §5); two agreeing ones of 1 m do.
  double max_expected_error_m = 1.0;
  void Check() const;
};

// The plain weighted average of ICIAP §3.3 (with the optional prior gate, vote and fill above):
// what the paper fuses, and what the scaling experiment (§4.3) re-fuses.
std::optional<Eigen::Vector2d> FuseWeighted(const std::vector<LandmarkEstimate>& estimates,
                                            const std::optional<Eigen::Vector2d>& prior = std::nullopt,
                                            const FusionOptions& options = {});

// The fused estimate `slowmark localize` writes (issue 22: no weak or unsupported landmark
// decides alone, an estimate far from the others' consensus is down-weighted):
//  1. the prior gate, as FuseWeighted;
//  2. the supported estimates are fused; unsupported ones only when no estimate is supported
//     (the fused row is then low-confidence);
//  3. robust consensus (iteratively reweighted least squares with Cauchy weights): start at
//     the weighted medoid (the estimate with the least weighted distance to the others), then
//     10 times: r_i = |p_i - μ|, w'_i = w_i / (1 + (r_i / c)^2), μ = Σ w'_i p_i / Σ w'_i.
//     With one estimate μ is that estimate; with two that disagree μ leans to the heavier;
//  4. the prior joins the final average with prior_weight, as in FuseWeighted;
//  5. support = the share of the fused estimates' weight w_i within agree_m of μ;
//     low-confidence when nothing was supported, support < min_agreement, or
//     1 / Σ_agreeing Precision() > max_expected_error_m. The weights that place μ are the
//     paper's, one per landmark; the confidence uses each estimate's expected error, which
//     says how far off this view's estimate is likely to be (a landmark of 1.5 m validation
//     median is 0.5 m off where its view is like its mapping views).
struct FusedEstimate {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, world
  double support = 0;          // 0..1
  bool low_confidence = false;
  bool from_prior = false;     // no landmark survived: the prior fills the frame
};
std::optional<FusedEstimate> Fuse(const std::vector<LandmarkEstimate>& estimates,
                                  const std::optional<Eigen::Vector2d>& prior = std::nullopt,
                                  const FusionOptions& options = {});

// The fusion weight of a landmark: 1 / its validation error (m), guarded against 0.
double WeightFromValidationError(double validation_error);

}  // namespace slowmark
