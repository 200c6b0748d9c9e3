#include "sfa/linear_sfa.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/memory_budget.h"
#include "core/options.h"
#include "sfa/simd_kernels.h"

namespace slowmark::sfa {

void LinearSfaOptions::Check() const {
  CheckOption(output_dim >= 0 && output_dim <= kMaxSfaDim, "LinearSfaOptions", "output_dim", "must be 0..8192",
              output_dim);
  CheckOption(rank_threshold >= 0 && rank_threshold < 1, "LinearSfaOptions", "rank_threshold",
              "must be in [0, 1)", rank_threshold);
}

void CheckSfaSize(long dim, long samples, const std::string& what, const std::string& advice) {
  const auto gb = [](double bytes) {
    std::ostringstream out;
    out.precision(2);
    out << bytes / 1e9 << " GB";
    return out.str();
  };
  if (dim > kMaxSfaDim) {
    std::ostringstream msg;
    msg << what << ": " << dim << " input dimensions exceed the limit of " << kMaxSfaDim
        << " for one SFA (its two covariances would take " << gb(2.0 * 8 * double(dim) * double(dim)) << ")";
    if (samples > 0 && samples <= dim) msg << ", and " << samples << " samples determine at most " << samples - 1 << " directions";
    msg << "; " << advice;
    throw Error(msg.str());
  }
  if (samples > 0 && double(samples) * double(dim) > double(kMaxSfaValues)) {
    std::ostringstream msg;
    msg << what << ": " << samples << " samples x " << dim << " dimensions exceed the limit of " << kMaxSfaValues
        << " values for training in memory (" << gb(8.0 * double(samples) * double(dim)) << "); " << advice;
    throw Error(msg.str());
  }
  // Two dim x dim covariances, the eigen-decompositions' workspace (about two more) and the
  // samples when they are held in memory.
  const double bytes = 8.0 * (4.0 * double(dim) * double(dim) + double(std::max(samples, 0L)) * double(dim));
  CheckMemory(bytes, what + " (" + std::to_string(samples) + " samples x " + std::to_string(dim) + " dimensions)",
              advice);
}

namespace {
int CheckedDim(int dim) {
  CheckSfaSize(dim, 0, "SFA input", "use fewer input dimensions or a hierarchy of small SFA nodes (sfa/hierarchy.h)");
  return dim;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
MomentAccumulator::MomentAccumulator(int dim, bool shift)
    : shift_(shift),
      reference_(Eigen::VectorXd::Zero(dim)),
      sum_outer_(Eigen::MatrixXd::Zero(dim, dim)),
      sum_(Eigen::VectorXd::Zero(dim)) {}

void MomentAccumulator::Add(const Eigen::Ref<const RowMatrix>& rows) {
  SLOWMARK_CHECK(rows.cols() == dim()) << "got " << rows.cols() << " columns, expected " << dim();
  if (rows.rows() == 0) return;
  if (shift_ && count_ == 0) reference_ = rows.row(0).transpose();
  if (shift_) {
    const RowMatrix shifted = rows.rowwise() - reference_.transpose();
    AddOuter(shifted);
    sum_.noalias() += shifted.colwise().sum().transpose();
  } else {
    AddOuter(rows);
    sum_.noalias() += rows.colwise().sum().transpose();
  }
  count_ += long(rows.rows());
}

void MomentAccumulator::AddOuter(const Eigen::Ref<const RowMatrix>& rows) {
  if (simd::Available()) {
    simd::AddGramLower(rows.data(), long(rows.rows()), long(rows.cols()), long(rows.outerStride()), sum_outer_.data(),
                       long(sum_outer_.outerStride()));
  } else {
    sum_outer_.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
  }
}

void MomentAccumulator::SumsAbout(const Eigen::VectorXd& point, Eigen::MatrixXd& outer,
                                  Eigen::VectorXd& sum) const {
  // x − p = (x − r) + d with d = r − p.
  const Eigen::VectorXd d = reference_ - point;
  outer = sum_outer_.selfadjointView<Eigen::Lower>();
  outer.noalias() += sum_ * d.transpose();
  outer.noalias() += d * sum_.transpose();
  outer.noalias() += double(count_) * d * d.transpose();
  sum = sum_ + double(count_) * d;
}

void MomentAccumulator::Merge(const MomentAccumulator& other) {
  SLOWMARK_CHECK(other.dim() == dim()) << "dims " << other.dim() << " vs " << dim();
  if (other.count_ == 0) return;
  if (count_ == 0) {
    *this = other;
    return;
  }
  Eigen::MatrixXd outer;
  Eigen::VectorXd sum;
  other.SumsAbout(reference_, outer, sum);
  sum_outer_.triangularView<Eigen::Lower>() += outer;
  sum_ += sum;
  count_ += other.count_;
}

Eigen::VectorXd MomentAccumulator::Mean() const {
  SLOWMARK_CHECK(count_ > 0) << "no samples";
  return reference_ + sum_ / double(count_);
}

Eigen::MatrixXd MomentAccumulator::Covariance(bool centred) const {
  SLOWMARK_CHECK(count_ >= 2) << "need at least 2 samples, got " << count_;
  const double n = double(count_);
  Eigen::MatrixXd outer;
  if (centred) {
    outer = sum_outer_.selfadjointView<Eigen::Lower>();
    outer.noalias() -= (sum_ / n) * sum_.transpose();
  } else {
    Eigen::VectorXd sum;
    SumsAbout(Eigen::VectorXd::Zero(dim()), outer, sum);
  }
  outer /= (n - 1.0);
  return 0.5 * (outer + outer.transpose());  // exactly symmetric
}

// ---------------------------------------------------------------------------------------------
SfaMoments::SfaMoments(int dim) : input_(dim, true), derivative_(dim, false) {}

void SfaMoments::AddDerivatives(const Eigen::Ref<const RowMatrix>& rows) { derivative_.Add(rows); }

void SfaMoments::Merge(const SfaMoments& other) {
  input_.Merge(other.input_);
  derivative_.Merge(other.derivative_);
}

// ---------------------------------------------------------------------------------------------
LinearSfa::LinearSfa(Eigen::VectorXd mean, Eigen::MatrixXd weights, Eigen::VectorXd delta,
                     int rank_deficit)
    : mean_(std::move(mean)),
      weights_(std::move(weights)),
      delta_(std::move(delta)),
      rank_deficit_(rank_deficit) {
  SLOWMARK_CHECK(mean_.size() == weights_.rows() && delta_.size() == weights_.cols())
      << "inconsistent shapes";
  bias_ = mean_.transpose() * weights_;
}

RowMatrix LinearSfa::Apply(const Eigen::Ref<const RowMatrix>& x) const {
  RowMatrix y(x.rows(), output_dim());
  ApplyInto(x, y);
  return y;
}

void LinearSfa::ApplyInto(const Eigen::Ref<const RowMatrix>& x, Eigen::Ref<RowMatrix> y) const {
  SLOWMARK_CHECK(x.cols() == input_dim()) << "input has " << x.cols() << " columns, SFA expects "
                                          << input_dim();
  SLOWMARK_CHECK(y.rows() == x.rows() && y.cols() == output_dim()) << "bad output shape";
  if (simd::Available() && x.rows() > 0) {
    simd::MatMul(x.data(), long(x.rows()), long(x.cols()), long(x.outerStride()), weights_.data(), long(weights_.cols()),
                 long(weights_.outerStride()), y.data(), long(y.outerStride()));
  } else {
    y.noalias() = x * weights_;
  }
  y.rowwise() -= bias_;
}

nlohmann::json LinearSfa::Write(ModelWriter& writer, const std::string& prefix) const {
  writer.Put(prefix + "mean", mean_);
  writer.Put(prefix + "weights", weights_);
  writer.Put(prefix + "bias", bias_);
  writer.Put(prefix + "delta", delta_);
  return {{"input_dim", input_dim()}, {"output_dim", output_dim()}, {"rank_deficit", rank_deficit_}};
}

LinearSfa LinearSfa::Read(const ModelReader& reader, const nlohmann::json& meta,
                          const std::string& prefix) {
  const int in = reader.Meta<int>(meta, "input_dim");
  const int out = reader.Meta<int>(meta, "output_dim");
  if (in < 1 || out < 1 || out > in)
    throw Error((reader.dir() / "model.json").string() + ": '" + prefix +
                "': bad shape " + std::to_string(in) + " -> " + std::to_string(out));
  LinearSfa sfa;
  sfa.mean_ = reader.Get(prefix + "mean", in, 1);
  sfa.weights_ = reader.Get(prefix + "weights", in, out);
  sfa.bias_ = reader.Get(prefix + "bias", 1, out);
  sfa.delta_ = reader.Get(prefix + "delta", out, 1);
  sfa.rank_deficit_ = reader.Meta<int>(meta, "rank_deficit");
  return sfa;
}

void LinearSfa::Save(const std::filesystem::path& dir) const {
  ModelWriter writer("linear_sfa");
  writer.meta()["sfa"] = Write(writer, "sfa.");
  writer.Save(dir);
}

LinearSfa LinearSfa::Load(const std::filesystem::path& dir) {
  const ModelReader reader = ModelReader::Load(dir);
  reader.RequireType("linear_sfa");
  return Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "sfa"), "sfa.");
}

// ---------------------------------------------------------------------------------------------
namespace {

// Whitening S (dim × r) with Sᵀ C S = I over the eigen-directions above the threshold.
Eigen::MatrixXd WhiteningByPca(const Eigen::MatrixXd& cov, double rank_threshold,
                               const std::string& what, int& rank_deficit) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> pca(cov);
  if (pca.info() != Eigen::Success) throw Error(what + ": eigen-decomposition of the covariance failed");
  const Eigen::VectorXd& values = pca.eigenvalues();  // ascending
  const double largest = values(values.size() - 1);
  if (!(largest > 0) || !std::isfinite(largest))
    throw Error(what + ": the input is constant (every dimension has zero variance); SFA needs varying input");
  const double cut = rank_threshold * largest;
  int first = 0;
  while (first < values.size() && !(values(first) > cut)) ++first;
  rank_deficit = first;
  const int rank = int(values.size()) - first;
  Eigen::MatrixXd whitening = pca.eigenvectors().rightCols(rank);
  for (int j = 0; j < rank; ++j) whitening.col(j) /= std::sqrt(values(first + j));
  return whitening;
}

// Deterministic sign: the largest-magnitude coefficient of each column is positive.
void FixSigns(Eigen::MatrixXd& vectors) {
  for (int j = 0; j < vectors.cols(); ++j) {
    Eigen::Index at;
    vectors.col(j).cwiseAbs().maxCoeff(&at);
    if (vectors(at, j) < 0) vectors.col(j) = -vectors.col(j);
  }
}

}  // namespace

LinearSfa SolveSfa(const SfaMoments& moments, const LinearSfaOptions& options, const std::string& what) {
  options.Check();
  const long samples = moments.input().count();
  const long derivatives = moments.derivative().count();
  if (samples < 2 || derivatives < 2) {
    std::ostringstream msg;
    msg << what << ": SFA needs at least 2 samples and 2 time derivatives (consecutive samples of one sequence), got "
        << samples << " samples and " << derivatives << " derivatives";
    throw Error(msg.str());
  }
  int rank_deficit = 0;
  const Eigen::MatrixXd whitening =
      WhiteningByPca(moments.input().Covariance(true), options.rank_threshold, what, rank_deficit);
  const int rank = int(whitening.cols());
  const int output_dim = options.output_dim == 0 ? rank : options.output_dim;
  if (output_dim > rank) {
    std::ostringstream msg;
    msg << what << ": output_dim " << output_dim << " exceeds the rank " << rank << " of the input covariance ("
        << moments.dim() << " dimensions, " << rank_deficit << " dropped below the relative threshold "
        << options.rank_threshold << "); use fewer outputs or more varied data";
    throw Error(msg.str());
  }
  Eigen::MatrixXd white_dcov = whitening.transpose() * moments.derivative().Covariance(false) * whitening;
  white_dcov = 0.5 * (white_dcov + white_dcov.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> slow(white_dcov);
  if (slow.info() != Eigen::Success) throw Error(what + ": eigen-decomposition of the derivative covariance failed");
  Eigen::MatrixXd rotation = slow.eigenvectors().leftCols(output_dim);  // ascending Δ
  FixSigns(rotation);
  return LinearSfa(moments.input().Mean(), whitening * rotation, slow.eigenvalues().head(output_dim),
                   rank_deficit);
}

// ---------------------------------------------------------------------------------------------
LinearSfaTrainer::LinearSfaTrainer(int input_dim, LinearSfaOptions options)
    : options_(options), moments_(CheckedDim(input_dim)) {
  options_.Check();
  SLOWMARK_CHECK(input_dim >= 1) << "input_dim " << input_dim;
}

void LinearSfaTrainer::AddChunk(const Eigen::Ref<const RowMatrix>& chunk) {
  if (chunk.cols() != moments_.dim()) {
    throw Error("SFA input: chunk has " + std::to_string(chunk.cols()) + " columns, expected " +
                std::to_string(moments_.dim()));
  }
  const Eigen::Index n = chunk.rows();
  if (n == 0) return;
  moments_.AddSamples(chunk);
  if (has_previous_) moments_.AddDerivatives(chunk.row(0) - previous_);
  if (n >= 2) moments_.AddDerivatives(chunk.bottomRows(n - 1) - chunk.topRows(n - 1));
  previous_ = chunk.row(n - 1);
  has_previous_ = true;
}

LinearSfa FitLinearSfa(const std::vector<RowMatrix>& sequences, const LinearSfaOptions& options) {
  options.Check();
  if (sequences.empty()) throw Error("SFA input: no sequences");
  long samples = 0;
  for (const auto& sequence : sequences) samples += long(sequence.rows());
  CheckSfaSize(long(sequences.front().cols()), samples, "SFA input",
               "use fewer input columns, more rows, or a hierarchy of small SFA nodes (sfa/hierarchy.h)");
  LinearSfaTrainer trainer(int(sequences.front().cols()), options);
  for (const auto& sequence : sequences) {
    trainer.AddChunk(sequence);
    trainer.EndSequence();
  }
  return trainer.Finish();
}

}  // namespace slowmark::sfa
