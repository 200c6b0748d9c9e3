#include "sfa/sfa_node.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sfa/expansion.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::Correlation;

// Wiskott & Sejnowski's classic example: the slow sin(t) is hidden in a nonlinear mixture.
RowMatrix WiskottInput(int n, Eigen::VectorXd* slow) {
  RowMatrix x(n, 2);
  if (slow) slow->resize(n);
  for (int i = 0; i < n; ++i) {
    const double t = 4 * M_PI * i / (n - 1);
    x(i, 0) = std::sin(t) + std::pow(std::cos(11 * t), 2);
    x(i, 1) = std::cos(11 * t);
    if (slow) (*slow)(i) = std::sin(t);
  }
  return x;
}

TEST(SfaNodeOptions, DefaultsPassCheck) { EXPECT_NO_THROW(SfaNodeOptions{}.Check()); }

TEST(SfaNodeOptions, RejectsBadValues) {
  SfaNodeOptions options;
  options.degree = 4;
  EXPECT_THROW(options.Check(), UsageError);
  options = {};
  options.reduce_dim = 2;
  options.output_dim = 6;  // quadratic of 2 has only 5 terms
  EXPECT_THROW(options.Check(), UsageError);
  options = {};
  options.noise_std = -1;
  EXPECT_THROW(options.Check(), UsageError);
}

// Issue 24 §3: a degree-2 node on 300 inputs (45450 expanded dimensions) died with a bare
// std::bad_alloc; it is refused before allocating, naming the largest input that fits.
TEST(SfaNode, TooLargeExpansionIsRefusedBeforeAllocating) {
  SfaNodeOptions options;
  options.reduce_dim = 0;
  options.output_dim = 2;
  try {
    FitSfaNode({RowMatrix::Random(3, 300)}, options);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("SFA node (degree-2 expansion of 300 inputs): 45450 input dimensions exceed the limit of 8192"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("at most 126 for degree 2"), std::string::npos) << m;
    EXPECT_NE(m.find("degree 1"), std::string::npos) << m;
  }
  options.degree = 3;
  EXPECT_THROW(FitSfaNode({RowMatrix::Random(3, 100000)}, options), Error);  // no overflow either
  options.reduce_dim = 1000000;
  EXPECT_THROW(options.Check(), UsageError);
}

TEST(SfaNode, WiskottExampleRecoversSinT) {
  Eigen::VectorXd slow;
  const RowMatrix x = WiskottInput(1000, &slow);
  SfaNodeOptions options;
  options.reduce_dim = 0;  // SFA2: quadratic expansion, then SFA
  options.output_dim = 1;
  const SfaNode node = FitSfaNode({x}, options);
  const double corr = Correlation(node.Apply(x).col(0), slow);
  EXPECT_GT(std::abs(corr), 0.99) << "correlation " << corr;
  // A linear SFA cannot: the fast part enters x1 quadratically.
  LinearSfaOptions linear;
  linear.output_dim = 1;
  EXPECT_LT(std::abs(Correlation(FitLinearSfa({x}, linear).Apply(x).col(0), slow)), 0.99);
}

TEST(SfaNode, ReductionStageThenExpansion) {
  Eigen::VectorXd slow;
  RowMatrix x2 = WiskottInput(1000, &slow);
  RowMatrix x(1000, 4);
  x.leftCols(2) = x2;
  x.col(2) = 0.5 * x2.col(0) + x2.col(1);
  x.col(3) = x2.col(1) - x2.col(0);
  SfaNodeOptions options;
  options.reduce_dim = 2;
  options.output_dim = 2;
  const SfaNode node = FitSfaNode({x}, options);
  EXPECT_TRUE(node.has_reduce());
  EXPECT_EQ(node.input_dim(), 4);
  EXPECT_EQ(node.expanded_dim(), 5);
  EXPECT_GT(std::abs(Correlation(node.Apply(x).col(0), slow)), 0.99);
}

TEST(SfaNode, ClippingBoundsOutputs) {
  const RowMatrix x = WiskottInput(500, nullptr);
  SfaNodeOptions options;
  options.reduce_dim = 0;
  options.output_dim = 3;
  options.clip = 0.5;
  const SfaNode node = FitSfaNode({x}, options);
  const RowMatrix y = node.Apply(x * 3.0);
  EXPECT_LE(y.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_DOUBLE_EQ(y.cwiseAbs().maxCoeff(), 0.5);  // far inputs do hit the bound
}

TEST(SfaNode, TrainingNoiseIsDeterministicAndChunkIndependent) {
  RowMatrix a = RowMatrix::Zero(10, 4), b = RowMatrix::Zero(10, 4);
  AddTrainingNoise(a, 0.1, 5, 2, 100);
  AddTrainingNoise(b.topRows(3), 0.1, 5, 2, 100);
  AddTrainingNoise(b.bottomRows(7), 0.1, 5, 2, 103);
  EXPECT_EQ(a, b);
  EXPECT_GT(a.cwiseAbs().maxCoeff(), 0.0);
  RowMatrix big = RowMatrix::Zero(20000, 5);
  AddTrainingNoise(big, 0.1, 1, 0, 0);
  EXPECT_NEAR(std::sqrt(big.array().square().mean()), 0.1, 0.002);
  EXPECT_NEAR(big.mean(), 0.0, 0.002);
  RowMatrix other = RowMatrix::Zero(10, 4);
  AddTrainingNoise(other, 0.1, 6, 2, 100);
  EXPECT_NE(a, other);
}

TEST(SfaNode, NoiseRegularizesButKeepsTheSlowFeature) {
  Eigen::VectorXd slow;
  const RowMatrix x = WiskottInput(1000, &slow);
  SfaNodeOptions options;
  options.reduce_dim = 0;
  options.output_dim = 1;
  options.noise_std = 0.02;
  const SfaNode node = FitSfaNode({x}, options);
  EXPECT_GT(std::abs(Correlation(node.Apply(x).col(0), slow)), 0.98);
}

TEST(SfaNode, StreamingEqualsBatch) {
  const RowMatrix x = WiskottInput(600, nullptr);
  RowMatrix x4(600, 3);
  x4 << x, x.col(0).cwiseProduct(x.col(1));
  SfaNodeOptions options;
  options.reduce_dim = 3;
  options.output_dim = 3;
  options.noise_std = 0.01;
  const std::vector<RowMatrix> data = {x4.topRows(350), x4.bottomRows(250)};
  const SfaNode all = TrainSfaNode(InMemorySequences(data, 0), options);
  for (long chunk : {1L, 100L}) {
    const SfaNode streamed = TrainSfaNode(InMemorySequences(data, chunk), options);
    EXPECT_LT((streamed.delta() - all.delta()).cwiseAbs().maxCoeff(), 1e-9 * all.delta().maxCoeff()) << chunk;
    EXPECT_LT((streamed.Apply(x4) - all.Apply(x4)).cwiseAbs().maxCoeff(), 1e-6) << chunk;
  }
}

}  // namespace
}  // namespace slowmark::sfa
