#include "sfa/linear_sfa.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::Correlation;
using test::SampleCovariance;
using test::Stack;

// Linear mixtures of sines of increasing frequency plus a little noise.
std::vector<RowMatrix> MixedSines(int sequences, int length, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  RowMatrix mixing(dim, dim);
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) mixing(i, j) = normal(rng);
  std::vector<RowMatrix> out;
  for (int s = 0; s < sequences; ++s) {
    RowMatrix sources(length, dim);
    for (int t = 0; t < length; ++t)
      for (int j = 0; j < dim; ++j)
        sources(t, j) = std::sin(2 * M_PI * (j + 1) * t / length + 0.7 * s + j) + 1e-4 * normal(rng);
    out.push_back(sources * mixing);
  }
  return out;
}

TEST(LinearSfaOptions, DefaultsPassCheck) { EXPECT_NO_THROW(LinearSfaOptions{}.Check()); }

TEST(LinearSfaOptions, RejectsBadValues) {
  LinearSfaOptions options;
  options.output_dim = -1;
  EXPECT_THROW(options.Check(), UsageError);
  options = {};
  options.rank_threshold = 1.5;
  EXPECT_THROW(options.Check(), UsageError);
}

TEST(LinearSfa, ConstraintsHoldOnTrainingData) {
  const auto sequences = MixedSines(3, 400, 5, 1);
  LinearSfaOptions options;
  options.output_dim = 4;
  const LinearSfa sfa = FitLinearSfa(sequences, options);
  ASSERT_EQ(sfa.output_dim(), 4);
  const RowMatrix y = sfa.Apply(Stack(sequences));
  EXPECT_LT(y.colwise().mean().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((SampleCovariance(y) - Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff(), 1e-6);
  for (int j = 1; j < 4; ++j) EXPECT_LE(sfa.delta()(j - 1), sfa.delta()(j));
  // Δ is the mean squared derivative (normalized by T_d − 1) within sequences.
  double sum = 0;
  long count = 0;
  for (const auto& s : sequences) {
    const RowMatrix ys = sfa.Apply(s);
    sum += (ys.bottomRows(ys.rows() - 1) - ys.topRows(ys.rows() - 1)).col(0).squaredNorm();
    count += long(ys.rows()) - 1;
  }
  EXPECT_NEAR(sum / double(count - 1), sfa.delta()(0), 1e-9);
}

TEST(LinearSfa, RecoversSlowestSource) {
  const auto sequences = MixedSines(1, 1000, 4, 2);
  LinearSfaOptions options;
  options.output_dim = 1;
  const LinearSfa sfa = FitLinearSfa(sequences, options);
  Eigen::VectorXd slow(1000);
  for (int t = 0; t < 1000; ++t) slow(t) = std::sin(2 * M_PI * t / 1000.0);
  EXPECT_GT(std::abs(Correlation(sfa.Apply(sequences[0]).col(0), slow)), 0.999);
}

TEST(LinearSfa, InvariantToAffineTransformOfInput) {
  const auto sequences = MixedSines(2, 500, 4, 3);
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) a(i, j) = normal(rng);
  Eigen::RowVectorXd b(4);
  b << 1e3, -250, 42, 7e2;
  std::vector<RowMatrix> transformed;
  for (const auto& s : sequences) transformed.push_back((s * a * 10.0).rowwise() + b);
  const LinearSfa plain = FitLinearSfa(sequences, {});
  const LinearSfa moved = FitLinearSfa(transformed, {});
  EXPECT_LT(((plain.delta() - moved.delta()).array() / plain.delta().array()).abs().maxCoeff(), 1e-7);
  const RowMatrix y1 = plain.Apply(Stack(sequences)), y2 = moved.Apply(Stack(transformed));
  for (int j = 0; j < 4; ++j) EXPECT_GT(std::abs(Correlation(y1.col(j), y2.col(j))), 1 - 1e-8) << "component " << j;
}

TEST(LinearSfa, StreamingEqualsBatch) {
  const auto sequences = MixedSines(2, 300, 5, 4);
  LinearSfaOptions options;
  options.output_dim = 3;
  auto train = [&](long chunk) {
    LinearSfaTrainer trainer(5, options);
    for (const auto& s : sequences) {
      for (long start = 0; start < s.rows(); start += chunk)
        trainer.AddChunk(s.middleRows(start, std::min<long>(chunk, long(s.rows()) - start)));
      trainer.EndSequence();
    }
    return trainer.Finish();
  };
  const LinearSfa all = train(1000000), hundred = train(100), single = train(1);
  for (const LinearSfa* other : {&hundred, &single}) {
    EXPECT_LT((other->delta() - all.delta()).cwiseAbs().maxCoeff(), 1e-10 * all.delta().maxCoeff());
    EXPECT_LT((other->weights() - all.weights()).cwiseAbs().maxCoeff(), 1e-8 * all.weights().cwiseAbs().maxCoeff());
    EXPECT_LT((other->mean() - all.mean()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(LinearSfa, NoDerivativeAcrossSequences) {
  // Two sequences far apart: joined as one sequence, the jump would dominate Δ.
  auto sequences = MixedSines(2, 200, 3, 5);
  sequences[1].array() += 100.0;
  LinearSfaTrainer trainer(3, {});
  for (const auto& s : sequences) {
    trainer.AddChunk(s);
    trainer.EndSequence();
  }
  EXPECT_EQ(trainer.moments().derivative().count(), 2 * 199);
  const LinearSfa sfa = trainer.Finish();
  double sum = 0;
  for (const auto& s : sequences) {
    const RowMatrix y = sfa.Apply(s);
    sum += (y.bottomRows(199) - y.topRows(199)).col(0).squaredNorm();
  }
  EXPECT_NEAR(sum / (2 * 199 - 1), sfa.delta()(0), 1e-9);
  const LinearSfa joined = FitLinearSfa({Stack(sequences)}, {});
  EXPECT_GT(joined.delta()(0), 2 * sfa.delta()(0));  // the gap matters when not separated
}

TEST(LinearSfa, ConstantInputThrowsClearError) {
  RowMatrix constant = RowMatrix::Constant(50, 3, 2.5);
  try {
    FitLinearSfa({constant}, {});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("constant"), std::string::npos) << e.what();
  }
}

TEST(LinearSfa, RankDeficitIsReducedByPca) {
  auto sequences = MixedSines(1, 500, 3, 6);
  RowMatrix x(500, 4);
  x.leftCols(3) = sequences[0];
  x.col(3) = 2.0 * x.col(0) - x.col(1);  // linearly dependent column
  const LinearSfa sfa = FitLinearSfa({x}, {});
  EXPECT_EQ(sfa.rank_deficit(), 1);
  EXPECT_EQ(sfa.output_dim(), 3);
  const RowMatrix y = sfa.Apply(x);
  EXPECT_LT((SampleCovariance(y) - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-6);
  LinearSfaOptions too_many;
  too_many.output_dim = 4;
  try {
    FitLinearSfa({x}, too_many);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank 3"), std::string::npos) << e.what();
  }
}

TEST(LinearSfa, TooFewSamplesThrows) {
  EXPECT_THROW(FitLinearSfa({RowMatrix::Random(1, 3)}, {}), Error);
  EXPECT_THROW(FitLinearSfa({RowMatrix::Random(1, 3), RowMatrix::Random(1, 3)}, {}), Error);
}

// Issue 24 §3: 3 samples x 10^4 columns grew to 2.4 GB and hung; the size is refused before
// anything is allocated, with what to do instead.
TEST(LinearSfa, TooManyDimensionsAreRefusedBeforeAllocating) {
  try {
    FitLinearSfa({RowMatrix::Random(3, 10000)}, {});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("10000 input dimensions exceed the limit of 8192"), std::string::npos) << m;
    EXPECT_NE(m.find("3 samples determine at most 2 directions"), std::string::npos) << m;
    EXPECT_NE(m.find("fewer input columns"), std::string::npos) << m;
  }
  EXPECT_THROW(LinearSfaTrainer(kMaxSfaDim + 1), Error);
  EXPECT_THROW(CheckSfaSize(100, kMaxSfaValues / 100 + 1, "x", "y"), Error);
  EXPECT_NO_THROW(CheckSfaSize(kMaxSfaDim, kMaxSfaValues / kMaxSfaDim, "x", "y"));
  LinearSfaOptions options;
  options.output_dim = kMaxSfaDim + 1;
  EXPECT_THROW(options.Check(), UsageError);
}

TEST(MomentAccumulator, MergeEqualsSinglePass) {
  const RowMatrix x = MixedSines(1, 300, 4, 8)[0].array() + 50.0;
  MomentAccumulator all(4), first(4), second(4);
  all.Add(x);
  first.Add(x.topRows(120));
  second.Add(x.bottomRows(180));
  first.Merge(second);
  EXPECT_EQ(first.count(), 300);
  EXPECT_LT((first.Covariance(true) - all.Covariance(true)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((first.Covariance(false) - all.Covariance(false)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((first.Mean() - all.Mean()).cwiseAbs().maxCoeff(), 1e-12);
  const RowMatrix centred = x.rowwise() - x.colwise().mean();
  EXPECT_LT((all.Covariance(true) - centred.transpose() * centred / 299.0).cwiseAbs().maxCoeff(), 1e-10);
}

}  // namespace
}  // namespace slowmark::sfa
