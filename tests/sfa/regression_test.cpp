#include "sfa/regression.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace slowmark::sfa {
namespace {

struct Data {
  RowMatrix features, targets;
};

// Targets are a quadratic function of the first two of five features, plus noise.
Data QuadraticData(int n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Data d{RowMatrix(n, 5), RowMatrix(n, 2)};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 5; ++j) d.features(i, j) = normal(rng);
    const double a = d.features(i, 0), b = d.features(i, 1);
    d.targets(i, 0) = 3 + 2 * a - b + 0.5 * a * b + noise * normal(rng);
    d.targets(i, 1) = -1 + a * a - 0.3 * b + noise * normal(rng);
  }
  return d;
}

TEST(RegressionOptions, DefaultsPassCheck) { EXPECT_NO_THROW(RegressionOptions{}.Check()); }

TEST(RegressionOptions, RejectsBadValues) {
  RegressionOptions options;
  options.lambdas = {};
  EXPECT_THROW(options.Check(), UsageError);
  options = {};
  options.folds = 1;
  EXPECT_THROW(options.Check(), UsageError);
}

TEST(Regression, RecoversQuadraticMapAndReportsErrors) {
  const Data d = QuadraticData(600, 0.05, 1);
  RegressionOptions options;
  options.num_features = 2;
  options.degree = 2;
  RegressionReport report;
  const RidgeRegressor model = TrainRegressor(d.features, d.targets, options, &report);
  EXPECT_EQ(report.samples, 600);
  EXPECT_EQ(report.cv_mean_errors.size(), options.lambdas.size());
  EXPECT_LT(report.train_mean_error, 0.1);
  EXPECT_LT(report.validation_mean_error, 0.12);
  EXPECT_GE(report.validation_mean_error, report.train_mean_error * 0.9);
  const Data fresh = QuadraticData(200, 0.0, 2);
  EXPECT_LT(RowErrors(model.Predict(fresh.features), fresh.targets).maxCoeff(), 0.2);
}

TEST(Regression, LinearModelCannotFitQuadraticMap) {
  const Data d = QuadraticData(400, 0.05, 3);
  RegressionOptions options;
  options.num_features = 2;
  options.degree = 1;
  RegressionReport report;
  TrainRegressor(d.features, d.targets, options, &report);
  EXPECT_GT(report.validation_mean_error, 0.5);
}

TEST(Regression, CrossValidationPrefersStrongRidgeForNoise) {
  // Targets independent of the features: the largest λ must win.
  Data d = QuadraticData(300, 0.0, 4);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 300; ++i) d.targets(i, 0) = normal(rng), d.targets(i, 1) = normal(rng);
  RegressionOptions options;
  options.num_features = 5;
  options.degree = 2;
  options.lambdas = {1e-8, 1e-3, 10.0};
  RegressionReport report;
  TrainRegressor(d.features, d.targets, options, &report);
  EXPECT_EQ(report.lambda, 10.0);
}

TEST(Regression, BadShapesThrow) {
  const Data d = QuadraticData(50, 0.0, 6);
  RegressionOptions options;
  options.num_features = 6;
  EXPECT_THROW(TrainRegressor(d.features, d.targets, options), Error);
  options.num_features = 2;
  EXPECT_THROW(TrainRegressor(d.features, d.targets.topRows(10), options), Error);
  EXPECT_THROW(TrainRegressor(d.features.topRows(5), d.targets.topRows(5), options), Error);
}

TEST(Regression, MedianOfValues) {
  Eigen::VectorXd v(4);
  v << 4, 1, 3, 2;
  EXPECT_DOUBLE_EQ(Median(v), 2.5);
  EXPECT_DOUBLE_EQ(Median(v.head(3)), 3);
}

}  // namespace
}  // namespace slowmark::sfa
