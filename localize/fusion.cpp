#include "localize/fusion.h"

#include <algorithm>

#include "core/options.h"

namespace slowmark {

void FusionOptions::Check() const {
  CheckOption(gate_radius >= 0, "FusionOptions", "gate_radius", "must be >= 0 m", gate_radius);
  CheckOption(prior_weight >= 0, "FusionOptions", "prior_weight", "must be >= 0 (1/m)", prior_weight);
  CheckOption(consensus_scale_m > 0, "FusionOptions", "consensus_scale_m", "must be > 0 m", consensus_scale_m);
  CheckOption(agree_m > 0, "FusionOptions", "agree_m", "must be > 0 m", agree_m);
  CheckOption(min_agreement >= 0 && min_agreement <= 1, "FusionOptions", "min_agreement", "must be in [0, 1]",
              min_agreement);
  CheckOption(max_expected_error_m > 0, "FusionOptions", "max_expected_error_m", "must be > 0 m", max_expected_error_m);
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

namespace {

// The estimate with the least weighted distance to the others (the first on ties).
Eigen::Vector2d WeightedMedoid(const std::vector<const LandmarkEstimate*>& set) {
  double best = 1e300;
  Eigen::Vector2d at = set.front()->position;
  for (const LandmarkEstimate* a : set) {
    double cost = 0;
    for (const LandmarkEstimate* b : set) cost += b->weight * (a->position - b->position).norm();
    if (cost < best) {
      best = cost;
      at = a->position;
    }
  }
  return at;
}

}  // namespace

std::optional<FusedEstimate> Fuse(const std::vector<LandmarkEstimate>& estimates,
                                  const std::optional<Eigen::Vector2d>& prior, const FusionOptions& options) {
  options.Check();
  std::vector<const LandmarkEstimate*> supported, unsupported;
  for (const LandmarkEstimate& e : estimates) {
    if (prior && options.gate_radius > 0 && (e.position - *prior).norm() > options.gate_radius) continue;
    if (!(e.weight > 0)) continue;
    (e.supported ? supported : unsupported).push_back(&e);
  }
  FusedEstimate out;
  if (supported.empty() && unsupported.empty()) {
    if (!(prior && options.fill_from_prior)) return std::nullopt;
    out.position = *prior;
    out.from_prior = true;
    out.low_confidence = true;
    return out;
  }
  const bool any_supported = !supported.empty();
  const std::vector<const LandmarkEstimate*>& set = any_supported ? supported : unsupported;
  Eigen::Vector2d mu = WeightedMedoid(set);
  const double c2 = options.consensus_scale_m * options.consensus_scale_m;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double total = 0;
  for (int iteration = 0; iteration < 10 && set.size() > 1; ++iteration) {
    sum.setZero();
    total = 0;
    for (const LandmarkEstimate* e : set) {
      const double w = e->weight / (1 + (e->position - mu).squaredNorm() / c2);
      sum += w * e->position;
      total += w;
    }
    mu = sum / total;
  }
  double agreeing = 0, all = 0, agreeing_precision = 0;
  for (const LandmarkEstimate* e : set) {
    all += e->weight;
    if ((e->position - mu).norm() > options.agree_m) continue;
    agreeing += e->weight;
    agreeing_precision += e->Precision();
  }
  if (prior && options.prior_weight > 0) {
    // The prior joins with its weight beside the consensus, which carries the landmarks' weight.
    mu = (all * mu + options.prior_weight * *prior) / (all + options.prior_weight);
  }
  out.position = mu;
  out.support = any_supported ? agreeing / all : 0;
  out.low_confidence = !any_supported || out.support < options.min_agreement || !(agreeing_precision > 0) ||
                       1.0 / agreeing_precision > options.max_expected_error_m;
  return out;
}

}  // namespace slowmark
