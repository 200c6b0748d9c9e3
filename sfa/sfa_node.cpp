#include "sfa/sfa_node.h"

#include <cmath>

#include "core/error.h"
#include "core/options.h"
#include "sfa/expansion.h"

namespace slowmark::sfa {

void SfaNodeOptions::Check() const {
  CheckOption(reduce_dim >= 0 && reduce_dim <= kMaxSfaDim, "SfaNodeOptions", "reduce_dim", "must be 0..8192",
              reduce_dim);
  CheckOption(output_dim >= 1 && output_dim <= kMaxSfaDim, "SfaNodeOptions", "output_dim", "must be 1..8192",
              output_dim);
  CheckOption(degree >= 1 && degree <= 3, "SfaNodeOptions", "degree", "must be 1, 2 or 3", degree);
  CheckOption(noise_std >= 0 && std::isfinite(noise_std), "SfaNodeOptions", "noise_std",
              "must be finite and >= 0", noise_std);
  CheckOption(clip >= 0 && std::isfinite(clip), "SfaNodeOptions", "clip", "must be finite and >= 0 (0 = off)",
              clip);
  CheckOption(rank_threshold >= 0 && rank_threshold < 1, "SfaNodeOptions", "rank_threshold",
              "must be in [0, 1)", rank_threshold);
  if (reduce_dim > 0) {
    const double n = reduce_dim;  // ExpandedDim in double: no int overflow for large reduce_dim
    const double expanded = n + (degree >= 2 ? n * (n + 1) / 2 : 0) + (degree >= 3 ? n * (n + 1) * (n + 2) / 6 : 0);
    CheckOption(output_dim <= expanded, "SfaNodeOptions", "output_dim",
                "must not exceed the expanded dimension of reduce_dim", output_dim);
  }
}

namespace {
inline std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
}  // namespace

void AddTrainingNoise(Eigen::Ref<RowMatrix> rows, double std, std::uint64_t seed, std::uint64_t stream,
                      std::uint64_t first_sample) {
  if (std <= 0) return;
  // Sum of four uniforms on [-1/2, 1/2) has variance 1/3.
  const double scale = std * std::sqrt(3.0) / 65536.0;
  const std::uint64_t base = SplitMix64(seed ^ SplitMix64(stream + 0x632be59bd9b4e019ull));
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    const std::uint64_t row_key = SplitMix64(base + first_sample + std::uint64_t(r));
    double* row = &rows(r, 0);
    for (Eigen::Index c = 0; c < rows.cols(); ++c) {
      const std::uint64_t bits = SplitMix64(row_key + std::uint64_t(c) * 0xd1b54a32d192ed03ull);
      const double sum = double(bits & 0xffff) + double((bits >> 16) & 0xffff) +
                         double((bits >> 32) & 0xffff) + double(bits >> 48) - 2.0 * 65535.0;
      row[c] += scale * sum;
    }
  }
}

// ---------------------------------------------------------------------------------------------
SfaNode::SfaNode(std::optional<LinearSfa> reduce, int degree, LinearSfa slow, double clip)
    : reduce_(std::move(reduce)), degree_(degree), slow_(std::move(slow)), clip_(clip) {
  const int reduced = reduce_ ? reduce_->output_dim() : -1;
  if (reduce_) {
    SLOWMARK_CHECK(ExpandedDim(reduced, degree_) == slow_.input_dim()) << "inconsistent node shapes";
  } else {
    // Recover n from the expanded dimension.
    int n = 1;
    while (ExpandedDim(n, degree_) < slow_.input_dim()) ++n;
    SLOWMARK_CHECK(ExpandedDim(n, degree_) == slow_.input_dim()) << "bad expanded dim " << slow_.input_dim();
    slow_input_dim_ = n;
  }
}

void SfaNode::ExpandInto(const Eigen::Ref<const RowMatrix>& x, RowMatrix& expanded, NodeScratch& scratch) const {
  if (x.cols() != input_dim())
    throw Error("SFA node: input has " + std::to_string(x.cols()) + " columns, node expects " +
                std::to_string(input_dim()));
  if (reduce_) {
    scratch.reduced.resize(x.rows(), reduce_->output_dim());
    reduce_->ApplyInto(x, scratch.reduced);
    expanded.resize(x.rows(), slow_.input_dim());
    PolynomialExpandInto(scratch.reduced, degree_, expanded);
  } else {
    expanded.resize(x.rows(), slow_.input_dim());
    PolynomialExpandInto(x, degree_, expanded);
  }
}

void SfaNode::ApplyInto(const Eigen::Ref<const RowMatrix>& x, Eigen::Ref<RowMatrix> y, NodeScratch& scratch) const {
  ExpandInto(x, scratch.expanded, scratch);
  slow_.ApplyInto(scratch.expanded, y);
  if (clip_ > 0) y = y.cwiseMax(-clip_).cwiseMin(clip_);
}

RowMatrix SfaNode::Apply(const Eigen::Ref<const RowMatrix>& x) const {
  RowMatrix y(x.rows(), output_dim());
  NodeScratch scratch;
  ApplyInto(x, y, scratch);
  return y;
}

nlohmann::json SfaNode::Write(ModelWriter& writer, const std::string& prefix) const {
  nlohmann::json meta = {{"degree", degree_}, {"clip", clip_}, {"has_reduce", has_reduce()},
                         {"input_dim", input_dim()}, {"output_dim", output_dim()}};
  if (reduce_) meta["reduce"] = reduce_->Write(writer, prefix + "reduce.");
  meta["slow"] = slow_.Write(writer, prefix + "slow.");
  return meta;
}

SfaNode SfaNode::Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix) {
  const int degree = reader.Meta<int>(meta, "degree");
  if (degree < 1 || degree > 3)
    throw Error((reader.dir() / "model.json").string() + ": field 'degree': must be 1..3, got " + std::to_string(degree));
  std::optional<LinearSfa> reduce;
  if (reader.Meta<bool>(meta, "has_reduce"))
    reduce = LinearSfa::Read(reader, reader.Meta<nlohmann::json>(meta, "reduce"), prefix + "reduce.");
  LinearSfa slow = LinearSfa::Read(reader, reader.Meta<nlohmann::json>(meta, "slow"), prefix + "slow.");
  if (reduce && ExpandedDim(reduce->output_dim(), degree) != slow.input_dim())
    throw Error((reader.dir() / "model.json").string() + ": node '" + prefix + "': reduce and slow stages do not fit");
  const double clip = reader.Meta<double>(meta, "clip");
  if (!(clip >= 0)) throw Error((reader.dir() / "model.json").string() + ": field 'clip': must be >= 0");
  return SfaNode(std::move(reduce), degree, std::move(slow), clip);
}

void SfaNode::Save(const std::filesystem::path& dir) const {
  ModelWriter writer("sfa_node");
  writer.meta()["node"] = Write(writer, "node.");
  writer.Save(dir);
}

SfaNode SfaNode::Load(const std::filesystem::path& dir) {
  const ModelReader reader = ModelReader::Load(dir);
  reader.RequireType("sfa_node");
  return Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "node"), "node.");
}

// ---------------------------------------------------------------------------------------------
InMemorySequences::InMemorySequences(const std::vector<RowMatrix>& sequences, long chunk_rows)
    : sequences_(sequences), chunk_rows_(chunk_rows) {
  if (sequences_.empty()) throw Error("SFA input: no sequences");
  for (const auto& s : sequences_)
    if (s.cols() != sequences_.front().cols()) throw Error("SFA input: sequences differ in dimension");
}

int InMemorySequences::dim() const { return int(sequences_.front().cols()); }

void InMemorySequences::ForEachChunk(const std::function<void(const RowMatrix&, bool)>& sink) const {
  for (const auto& sequence : sequences_) {
    const long n = long(sequence.rows());
    const long step = chunk_rows_ > 0 ? chunk_rows_ : std::max(1L, n);
    for (long start = 0; start < n; start += step) {
      const long rows = std::min(step, n - start);
      sink(sequence.middleRows(start, rows), start + rows >= n);
    }
  }
}

// ---------------------------------------------------------------------------------------------
namespace {
// ExpandedDim without overflow (n up to 2^31, degree 1..3).
long ExpandedDimLong(long n, int degree) {
  double d = double(n);
  if (degree >= 2) d += double(n) * double(n + 1) / 2;
  if (degree >= 3) d += double(n) * double(n + 1) * double(n + 2) / 6;
  return d > double(kMaxSfaValues) ? kMaxSfaValues + 1 : long(d);
}

// Refuses a node whose stages exceed the SFA size limits, before anything is allocated.
void CheckNodeSize(long dim, long samples, const SfaNodeOptions& options) {
  const std::string what = "SFA node";
  if (options.reduce_dim > 0)
    CheckSfaSize(dim, samples, what + " (reduction stage)",
                 "use fewer input columns, more rows, or a hierarchy of small SFA nodes (sfa/hierarchy.h)");
  const long n = options.reduce_dim > 0 ? options.reduce_dim : dim;
  const long expanded = ExpandedDimLong(n, options.degree);
  if (expanded <= kMaxSfaDim && (samples <= 0 || double(samples) * double(expanded) <= double(kMaxSfaValues)))
    return;
  long max_n = 1;
  while (ExpandedDimLong(max_n + 1, options.degree) <= kMaxSfaDim) ++max_n;
  CheckSfaSize(expanded, samples,
               what + " (degree-" + std::to_string(options.degree) + " expansion of " + std::to_string(n) + " inputs)",
               "use fewer input columns (at most " + std::to_string(max_n) + " for degree " +
                   std::to_string(options.degree) + "), degree 1 (linear SFA), a reduction stage (reduce_dim), more " +
                   "rows, or a hierarchy of small SFA nodes (sfa/hierarchy.h)");
}
}  // namespace

SfaNode TrainSfaNode(const ChunkSource& source, const SfaNodeOptions& options) {
  options.Check();
  const int dim = source.dim();
  CheckNodeSize(dim, 0, options);
  LinearSfaOptions stage;
  stage.rank_threshold = options.rank_threshold;
  std::optional<LinearSfa> reduce;
  if (options.reduce_dim > 0) {
    stage.output_dim = options.reduce_dim;
    LinearSfaTrainer trainer(dim, stage);
    source.ForEachChunk([&](const RowMatrix& chunk, bool ends) {
      trainer.AddChunk(chunk);
      if (ends) trainer.EndSequence();
    });
    reduce = SolveSfa(trainer.moments(), stage, "SFA node (reduction stage)");
  }
  const int expanded_dim = ExpandedDim(reduce ? reduce->output_dim() : dim, options.degree);
  // A provisional node whose slow stage is the identity gives the expansion.
  const SfaNode expander(reduce, options.degree,
                         LinearSfa(Eigen::VectorXd::Zero(expanded_dim), Eigen::MatrixXd::Identity(expanded_dim, expanded_dim),
                                   Eigen::VectorXd::Zero(expanded_dim), 0),
                         0.0);
  stage.output_dim = options.output_dim;
  LinearSfaTrainer trainer(expanded_dim, stage);
  NodeScratch scratch;
  RowMatrix expanded;
  std::uint64_t sample = 0;
  source.ForEachChunk([&](const RowMatrix& chunk, bool ends) {
    expander.ExpandInto(chunk, expanded, scratch);
    AddTrainingNoise(expanded, options.noise_std, options.random_seed, 0, sample);
    sample += std::uint64_t(chunk.rows());
    trainer.AddChunk(expanded);
    if (ends) trainer.EndSequence();
  });
  LinearSfa slow = SolveSfa(trainer.moments(), stage, "SFA node (expanded stage)");
  return SfaNode(std::move(reduce), options.degree, std::move(slow), options.clip);
}

SfaNode FitSfaNode(const std::vector<RowMatrix>& sequences, const SfaNodeOptions& options) {
  options.Check();
  long samples = 0;
  for (const auto& sequence : sequences) samples += long(sequence.rows());
  if (!sequences.empty()) CheckNodeSize(long(sequences.front().cols()), samples, options);
  return TrainSfaNode(InMemorySequences(sequences), options);
}

}  // namespace slowmark::sfa
