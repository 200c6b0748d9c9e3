#include "localize/estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace slowmark {
namespace {

struct Data {
  RowMatrix features, targets;
  std::vector<bool> mask;  // every fifth block of 100 samples held out
};

// Features uniform on [0, 4]^2 (columns 2-3: noise); targets from `f(a, b)`.
template <typename F>
Data Make(F f) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 4);
  Data d{RowMatrix(3000, 4), RowMatrix(3000, 2), std::vector<bool>(3000)};
  for (int i = 0; i < 3000; ++i) {
    for (int j = 0; j < 4; ++j) d.features(i, j) = u(rng);
    const auto [x, y] = f(d.features(i, 0), d.features(i, 1));
    d.targets.row(i) << x, y;
    d.mask[size_t(i)] = (i / 100) % 5 == 2;
  }
  return d;
}

std::vector<sfa::RegressionOptions> Ridge() {
  sfa::RegressionOptions o;
  o.num_features = 4;
  o.degree = 3;
  return {o};
}

std::vector<sfa::KnnOptions> Knn() { return {sfa::KnnOptions{2, 5}}; }

TEST(FitAndValidate, KeepsTheKnnMeanWhereTheMapIsLocal) {
  // A steep, wavy map no cubic expansion follows.
  const Data d = Make([](double a, double b) { return std::pair{a + 2 * std::sin(4 * a), b + 2 * std::cos(4 * b)}; });
  EstimatorReport ridge_alone, with_knn;
  FitAndValidate(d.features, d.targets, d.mask, Ridge(), {}, &ridge_alone);
  const PositionRegressor reg = FitAndValidate(d.features, d.targets, d.mask, Ridge(), Knn(), &with_knn);
  ASSERT_FALSE(reg.knn().empty());
  EXPECT_EQ(with_knn.knn_k, 5);
  EXPECT_EQ(with_knn.knn_features, 2);
  EXPECT_LT(with_knn.validation_median, 0.7 * ridge_alone.validation_median);
  const RowMatrix q = d.features.topRows(10);
  EXPECT_TRUE(reg.Predict(q).isApprox(0.5 * (reg.ridge().Predict(q) + reg.knn().Predict(q))));
}

TEST(FitAndValidate, KeepsRidgeAloneWhereItIsExact) {
  const Data d = Make([](double a, double b) { return std::pair{1 + 2 * a - b, 0.5 * a + 3 * b}; });
  EstimatorReport report;
  const PositionRegressor reg = FitAndValidate(d.features, d.targets, d.mask, Ridge(), Knn(), &report);
  EXPECT_TRUE(reg.knn().empty());
  EXPECT_EQ(report.knn_k, 0);
  EXPECT_LT(report.validation_median, 1e-3);
}

}  // namespace
}  // namespace slowmark
