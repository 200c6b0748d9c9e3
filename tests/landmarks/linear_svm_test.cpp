// The linear SVM (landmarks/linear_svm.h): separation, optimality of the dual coordinate
// descent, the class weights and the options' checks.
#include "landmarks/linear_svm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace slowmark {
namespace {

// n samples of 2 features: positives (every 4th) around (+3, 0), negatives around (-3, 0).
void TwoClusters(int n, std::vector<float>* x, std::vector<int>* y) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0, 1);
  for (int i = 0; i < n; ++i) {
    const int label = i % 4 == 0 ? 1 : -1;
    x->push_back(g(rng) + 3 * label);
    x->push_back(g(rng));
    y->push_back(label);
  }
}

TEST(LinearSvm, SeparatesSeparableData) {
  std::vector<float> x;
  std::vector<int> y;
  TwoClusters(400, &x, &y);
  LinearSvmOptions o;
  o.c = 1;
  const LinearSvm svm = TrainLinearSvm(x, 2, y, o);
  int errors = 0;
  for (int i = 0; i < 400; ++i) errors += (svm.Score(&x[size_t(2 * i)]) > 0) != (y[size_t(i)] > 0);
  EXPECT_LT(errors, 8);
  EXPECT_GT(svm.w[0], std::abs(svm.w[1]));
  // The primal objective is (nearly) optimal: ten times more passes do not improve it by 1 %.
  auto primal = [&](const LinearSvm& s) {
    const double pos_c = o.c * 300.0 / 100.0;  // balanced: n_neg / n_pos
    double loss = 0;
    for (int i = 0; i < 400; ++i)
      loss += (y[size_t(i)] > 0 ? pos_c : o.c) * std::max(0.0, 1 - y[size_t(i)] * s.Score(&x[size_t(2 * i)]));
    return 0.5 * (s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.b * s.b) + loss;
  };
  LinearSvmOptions longer = o;
  longer.max_epochs = 600;
  longer.tolerance = 1e-4;
  EXPECT_LT(primal(svm), 1.01 * primal(TrainLinearSvm(x, 2, y, longer)));
}

TEST(LinearSvm, TheSameSeedGivesTheSameWeights) {
  std::vector<float> x;
  std::vector<int> y;
  TwoClusters(200, &x, &y);
  LinearSvmOptions o;
  const LinearSvm a = TrainLinearSvm(x, 2, y, o), b = TrainLinearSvm(x, 2, y, o);
  EXPECT_EQ(a.w, b.w);
  EXPECT_EQ(a.b, b.b);
  EXPECT_GE(a.epochs, 1);
  EXPECT_LE(a.epochs, o.max_epochs);
}

TEST(LinearSvm, ThePositivesWeightMovesTheBoundary) {
  // Overlapping classes: weighting the positives up moves the boundary towards the negatives,
  // so that more positives and more negatives score above 0.
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0, 1);
  std::vector<float> x;
  std::vector<int> y;
  for (int i = 0; i < 600; ++i) {
    const int label = i % 2 ? 1 : -1;
    x.push_back(g(rng) + 0.5f * label);
    y.push_back(label);
  }
  auto above = [&](double positive_weight) {
    LinearSvmOptions o;
    o.c = 1;
    o.positive_weight = positive_weight;
    const LinearSvm svm = TrainLinearSvm(x, 1, y, o);
    int n = 0;
    for (size_t i = 0; i < y.size(); ++i) n += svm.Score(&x[i]) > 0;
    return n;
  };
  EXPECT_GT(above(10), above(1) + 60);
  EXPECT_LT(above(0.1), above(1) - 60);
}

TEST(LinearSvm, OptionsAreChecked) {
  EXPECT_NO_THROW(LinearSvmOptions().Check());
  LinearSvmOptions o;
  o.c = 0;
  EXPECT_THROW(o.Check(), std::exception);
  o = LinearSvmOptions();
  o.max_epochs = 0;
  EXPECT_THROW(o.Check(), std::exception);
  o = LinearSvmOptions();
  o.positive_weight = -1;
  EXPECT_THROW(o.Check(), std::exception);
}

}  // namespace
}  // namespace slowmark
