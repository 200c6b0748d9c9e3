// SFA nodes (ICIAP §3.2; Franzius et al. 2007; MDP's SFA2Node and the SFA → expansion → SFA
// nodes of its hinet networks): the nonlinear building block of hierarchical networks.
//
//   x ─ reduce: linear SFA to reduce_dim (optional) ─ polynomial expansion (degree 2 by
//     default: n + n(n+1)/2 terms) ─ [+ training noise] ─ linear SFA to output_dim ─ clip ─ y
//
// With reduce_dim = 0 there is no reduction stage, which is exactly MDP's SFA2Node
// (quadratic expansion then SFA). Training noise is added to the expanded signal during
// training only (never at execution); it regularizes nearly degenerate expansions. The noise
// is approximately Gaussian (sum of four uniforms) and is a pure function of
// (random_seed, stream, sample index, dimension), so it does not depend on how the data is
// chunked or on the number of threads. Clipping bounds the outputs to [−clip, clip] (in
// output standard deviations), protecting higher layers from outliers in new data.
// Training needs two passes over the data when there is a reduction stage (one per SFA).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "sfa/linear_sfa.h"

namespace slowmark::sfa {

struct SfaNodeOptions {
  int reduce_dim = 32;            // outputs of the first, linear SFA (0 = no reduction stage; <= 8192)
  int output_dim = 32;            // slow features out (1..8192; each SFA's input <= kMaxSfaDim)
  int degree = 2;                 // degree of the polynomial expansion (1..3)
  double noise_std = 0.0;         // std. dev. of training noise on the expanded signal (>= 0)
  double clip = 0.0;              // outputs clipped to [-clip, clip], in output std. devs. (0 = off)
  double rank_threshold = 1e-10;  // relative PCA cut-off of both SFAs (see LinearSfaOptions)
  std::uint64_t random_seed = 1;  // seed of the training noise
  void Check() const;
};

// Adds approximately Gaussian noise of std. dev. `std` to every entry; row r gets the noise
// of sample index first_sample + r of `stream`. Deterministic in all its arguments.
void AddTrainingNoise(Eigen::Ref<RowMatrix> rows, double std, std::uint64_t seed, std::uint64_t stream,
                      std::uint64_t first_sample);

// Buffers reused across calls of SfaNode::ApplyInto (one per thread).
struct NodeScratch {
  RowMatrix reduced;
  RowMatrix expanded;
};

class SfaNode {
 public:
  SfaNode() = default;
  SfaNode(std::optional<LinearSfa> reduce, int degree, LinearSfa slow, double clip);

  int input_dim() const { return reduce_ ? reduce_->input_dim() : slow_input_dim_; }
  int output_dim() const { return slow_.output_dim(); }
  int expanded_dim() const { return int(slow_.input_dim()); }
  bool has_reduce() const { return reduce_.has_value(); }
  const LinearSfa& reduce() const { return *reduce_; }
  const LinearSfa& slow() const { return slow_; }
  int degree() const { return degree_; }
  double clip() const { return clip_; }
  const Eigen::VectorXd& delta() const { return slow_.delta(); }  // Δ of the outputs, ascending

  // Reduction and expansion only (the input of the final SFA, without noise).
  void ExpandInto(const Eigen::Ref<const RowMatrix>& x, RowMatrix& expanded, NodeScratch& scratch) const;
  // y = clip(slow(expand(reduce(x)))); y must be x.rows() × output_dim().
  void ApplyInto(const Eigen::Ref<const RowMatrix>& x, Eigen::Ref<RowMatrix> y, NodeScratch& scratch) const;
  RowMatrix Apply(const Eigen::Ref<const RowMatrix>& x) const;

  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static SfaNode Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);
  void Save(const std::filesystem::path& dir) const;  // model type "sfa_node"
  static SfaNode Load(const std::filesystem::path& dir);

 private:
  std::optional<LinearSfa> reduce_;
  int degree_ = 2;
  int slow_input_dim_ = 0;  // input dim when there is no reduction stage
  LinearSfa slow_;
  double clip_ = 0.0;
};

// A replayable stream of sequences of row samples. ForEachChunk must deliver the same
// chunks, in time order, on every call; `sequence_ends` marks a sequence's last chunk.
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  virtual int dim() const = 0;
  virtual void ForEachChunk(const std::function<void(const RowMatrix& chunk, bool sequence_ends)>& sink) const = 0;
};

// In-memory sequences delivered in chunks of chunk_rows rows (0 = a sequence per chunk).
class InMemorySequences : public ChunkSource {
 public:
  InMemorySequences(const std::vector<RowMatrix>& sequences, long chunk_rows = 0);
  int dim() const override;
  void ForEachChunk(const std::function<void(const RowMatrix&, bool)>& sink) const override;

 private:
  const std::vector<RowMatrix>& sequences_;
  long chunk_rows_;
};

// Trains a node from a stream (one pass per SFA stage). Throws Error on bad or constant data,
// and before allocating when a stage exceeds the size limits (kMaxSfaDim after the expansion:
// e.g. degree 2 of more than 126 inputs without a reduction stage; FitSfaNode also checks
// samples × dimensions against kMaxSfaValues); the message says what to do instead.
SfaNode TrainSfaNode(const ChunkSource& source, const SfaNodeOptions& options);
SfaNode FitSfaNode(const std::vector<RowMatrix>& sequences, const SfaNodeOptions& options);

}  // namespace slowmark::sfa
