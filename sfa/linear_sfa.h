// Linear Slow Feature Analysis (ICIAP paper §3.2; Wiskott & Sejnowski 2002; MDP's SFANode is
// the reference semantics).
//
// Given time series x(t) (one or more sequences), finds the linear functions
// y_j = w_jᵀ (x − mean) that minimize Δ(y_j) = ⟨ẏ_j²⟩ under the constraints ⟨y_j⟩ = 0,
// ⟨y_j²⟩ = 1 and ⟨y_i y_j⟩ = 0 (i < j), ordered by ascending Δ.
//
// Definitions, matching MDP (mdp.nodes.SFANode, mdp.utils.CovarianceMatrix):
//   - the derivative is ẋ[t] = x[t+1] − x[t], taken only between consecutive samples of the
//     same sequence (never across the gap between two sequences); time step = 1 sample;
//   - C = Σ(x − x̄)(x − x̄)ᵀ / (T − 1) over all T samples (centred input covariance);
//   - Ċ = Σ ẋẋᵀ / (T_d − 1) over all T_d derivatives (not centred);
//   - Δ_j are the generalized eigenvalues of Ċ w = Δ C w, ascending, and the outputs on the
//     training data have mean 0 and covariance I (normalized by T − 1, like C).
// Rank deficits: the problem is solved by whitening C by PCA. Eigen-directions of C whose
// eigenvalue is below `rank_threshold` × (largest eigenvalue) are dropped (a relative
// threshold, so the result does not depend on the input's scale). When every eigenvalue is
// zero the input is constant and training throws Error.
// Training streams: sums are accumulated chunk by chunk in float64 with blocked Eigen
// products, so memory is O(dim²) whatever the number of samples.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/model_folder.h"

namespace slowmark::sfa {

// Samples are rows (one row per time step); columns are input dimensions.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Size limits of one SFA problem (docs/sfa.md, "Limits"), checked before anything is allocated:
//   - kMaxSfaDim: input dimensions of one linear SFA (after any expansion). Its two dim × dim
//     covariances take 2 · 8 · dim² bytes (1 GiB at the limit) and the eigen-decompositions
//     grow as dim³; larger problems are what hierarchical networks (sfa/hierarchy.h) are for.
//   - kMaxSfaValues: samples × dimensions of the in-memory fits (FitLinearSfa, FitSfaNode),
//     2 GiB of float64.
inline constexpr int kMaxSfaDim = 8192;
inline constexpr long kMaxSfaValues = 1L << 28;

// Throws Error unless dim <= kMaxSfaDim and samples · dim <= kMaxSfaValues. The message names
// `what`, the sizes and the memory they would take, then `advice` (what to do instead).
void CheckSfaSize(long dim, long samples, const std::string& what, const std::string& advice);

struct LinearSfaOptions {
  int output_dim = 0;             // slow features kept (0..8192; 0 = all the rank allows)
  double rank_threshold = 1e-10;  // relative eigenvalue cut-off of the PCA reduction (0..1)
  void Check() const;
};

// Streaming first and second moments of row samples, in float64. With `shift`, samples are
// shifted by the first sample seen (a reference point) before summing, which keeps the centred
// covariance accurate when the mean is large compared to the spread.
class MomentAccumulator {
 public:
  explicit MomentAccumulator(int dim = 0, bool shift = true);
  int dim() const { return int(sum_.size()); }
  long count() const { return count_; }
  // Adds every row of `rows` (rows.cols() == dim()).
  void Add(const Eigen::Ref<const RowMatrix>& rows);
  // Adds the moments of `other` (same dim; any reference point).
  void Merge(const MomentAccumulator& other);
  Eigen::VectorXd Mean() const;
  // Σ(x − x̄)(x − x̄)ᵀ/(T − 1) when centred, else Σxxᵀ/(T − 1) (second moments about 0).
  // Requires count() >= 2.
  Eigen::MatrixXd Covariance(bool centred) const;

 private:
  void AddOuter(const Eigen::Ref<const RowMatrix>& rows);  // lower triangle += rowsᵀ·rows
  // Σ(x−p)(x−p)ᵀ and Σ(x−p) about another point p.
  void SumsAbout(const Eigen::VectorXd& point, Eigen::MatrixXd& outer, Eigen::VectorXd& sum) const;

  bool shift_ = true;
  Eigen::VectorXd reference_;  // subtracted before summing (first sample, or 0 without shift)
  Eigen::MatrixXd sum_outer_;  // Σ (x−r)(x−r)ᵀ, lower triangle kept during accumulation
  Eigen::VectorXd sum_;        // Σ (x−r)
  long count_ = 0;
};

// The moments that define an SFA problem: input samples and their time derivatives.
class SfaMoments {
 public:
  explicit SfaMoments(int dim = 0);
  int dim() const { return input_.dim(); }
  void AddSamples(const Eigen::Ref<const RowMatrix>& rows) { input_.Add(rows); }
  // Derivative rows are not shifted: they are accumulated about zero.
  void AddDerivatives(const Eigen::Ref<const RowMatrix>& rows);
  void Merge(const SfaMoments& other);
  const MomentAccumulator& input() const { return input_; }
  const MomentAccumulator& derivative() const { return derivative_; }

 private:
  MomentAccumulator input_;
  MomentAccumulator derivative_;
};

// A trained linear SFA: y = x·W − bias, with bias = meanᵀ·W.
class LinearSfa {
 public:
  LinearSfa() = default;
  LinearSfa(Eigen::VectorXd mean, Eigen::MatrixXd weights, Eigen::VectorXd delta, int rank_deficit);

  int input_dim() const { return int(weights_.rows()); }
  int output_dim() const { return int(weights_.cols()); }
  const Eigen::VectorXd& mean() const { return mean_; }     // training input mean
  const Eigen::MatrixXd& weights() const { return weights_; }  // input_dim × output_dim
  const Eigen::VectorXd& delta() const { return delta_; }   // Δ per output, ascending
  int rank_deficit() const { return rank_deficit_; }        // directions dropped by PCA

  // Applies to rows of x (x.cols() == input_dim()); returns rows × output_dim().
  RowMatrix Apply(const Eigen::Ref<const RowMatrix>& x) const;
  // Same into a preallocated y (rows × output_dim()); no allocation.
  void ApplyInto(const Eigen::Ref<const RowMatrix>& x, Eigen::Ref<RowMatrix> y) const;

  // Embeds into a model under `prefix` (arrays "<prefix>mean", ...); returns the metadata.
  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static LinearSfa Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);
  // A model folder of type "linear_sfa".
  void Save(const std::filesystem::path& dir) const;
  static LinearSfa Load(const std::filesystem::path& dir);

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd weights_;
  Eigen::RowVectorXd bias_;
  Eigen::VectorXd delta_;
  int rank_deficit_ = 0;
};

// Solves the SFA problem of accumulated moments. Throws Error when there are fewer than 2
// samples or 2 derivatives, when the input is constant, or when options.output_dim exceeds
// the input's rank. `what` names the data in error messages.
LinearSfa SolveSfa(const SfaMoments& moments, const LinearSfaOptions& options,
                   const std::string& what = "SFA input");

// Streaming trainer: feed each sequence as one or more chunks, in time order.
class LinearSfaTrainer {
 public:
  // Throws Error when input_dim > kMaxSfaDim (before allocating the moments).
  LinearSfaTrainer(int input_dim, LinearSfaOptions options = {});
  // Adds the next chunk of the current sequence; the derivative between the previous chunk's
  // last row and this chunk's first row is included.
  void AddChunk(const Eigen::Ref<const RowMatrix>& chunk);
  // Ends the current sequence: the next chunk starts a new one (no derivative across).
  void EndSequence() { has_previous_ = false; }
  const SfaMoments& moments() const { return moments_; }
  LinearSfa Finish() const { return SolveSfa(moments_, options_); }

 private:
  LinearSfaOptions options_;
  SfaMoments moments_;
  Eigen::RowVectorXd previous_;
  bool has_previous_ = false;
};

// Convenience: trains on in-memory sequences (each a samples × dim matrix). Throws Error
// (CheckSfaSize) above the size limits.
LinearSfa FitLinearSfa(const std::vector<RowMatrix>& sequences, const LinearSfaOptions& options);

}  // namespace slowmark::sfa
