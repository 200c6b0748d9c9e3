#include "localize/fusion.h"

#include <algorithm>

#include "core/options.h"

namespace slowmark {

void FusionOptions::Check() const {
  CheckOption(gate_radius >= 0, "FusionOptions", "gate_radius", "must be >= 0 m", gate_radius);
  CheckOption(prior_weight >= 0, "FusionOptions", "prior_weight", "must be >= 0 (1/m)", prior_weight);
}

double WeightFromValidationError(double validation_error) { return 1.0 / std::max(validation_error, 1e-3); }

std::optional<Eigen::Vector2d> FuseWeighted(const std::vector<LandmarkEstimate>& estimates,
                                            const std::optional<Eigen::Vector2d>& prior,
                                            const FusionOptions& options) {
  options.Check();
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double total = 0;
  for (const LandmarkEstimate& e : estimates) {
    if (prior && options.gate_radius > 0 && (e.position - *prior).norm() > options.gate_radius) continue;
    sum += e.weight * e.position;
    total += e.weight;
  }
  if (total > 0 && prior && options.prior_weight > 0) {
    sum += options.prior_weight * *prior;
    total += options.prior_weight;
  }
  if (total > 0) return Eigen::Vector2d(sum / total);
  if (prior && options.fill_from_prior) return prior;
  return std::nullopt;
}

}  // namespace slowmark
