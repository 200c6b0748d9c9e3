#include "sfa/knn_regressor.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/model_folder.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

RowMatrix Random(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  RowMatrix x(n, dim);
  for (long i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
  return x;
}

TEST(KnnOptions, RejectsBadValues) {
  KnnOptions o;
  EXPECT_NO_THROW(o.Check());
  o.k = 0;
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.num_features = 0;
  EXPECT_THROW(o.Check(), UsageError);
}

// Training points on a 1-D line (feature 0 = i, feature 1 = noise the model must ignore when
// num_features = 1); target = (i, 2 i).
TEST(KnnRegressor, AveragesTheNearestNeighboursByInverseDistance) {
  RowMatrix f(5, 2), y(5, 2);
  for (int i = 0; i < 5; ++i) {
    f.row(i) << i, 100.0 * (i % 2);
    y.row(i) << i, 2.0 * i;
  }
  KnnOptions o;
  o.num_features = 1;
  o.k = 2;
  const KnnRegressor model = FitKnn(f, y, o);
  RowMatrix q(3, 2);
  q << 0.0, -50,  // on a sample: the weight 1 / 1e-3 dominates its neighbour's 1 / 1
      2.5, 7,     // half-way between 2 and 3: their mean
      10.0, 0;    // past the end: the two nearest, 4 and 3, weighted 1/6 and 1/7
  const RowMatrix p = model.Predict(q);
  EXPECT_NEAR(p(0, 0), (0.0 / 1e-3 + 1.0 / 1.001) / (1 / 1e-3 + 1 / 1.001), 1e-12);
  EXPECT_NEAR(p(1, 0), 2.5, 1e-12);
  EXPECT_NEAR(p(1, 1), 5.0, 1e-12);
  EXPECT_NEAR(p(2, 0), (4.0 / 6.001 + 3.0 / 7.001) / (1 / 6.001 + 1 / 7.001), 1e-12);
}

// A target no low-degree polynomial fits (a checkerboard of two values) is learnt locally.
TEST(KnnRegressor, LearnsALocalFunctionFromDenseSamples) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 4);
  auto target = [](double a, double b) { return ((int(a) + int(b)) % 2) ? 1.0 : -1.0; };
  RowMatrix f(4000, 2), y(4000, 1);
  for (int i = 0; i < 4000; ++i) {
    f.row(i) << u(rng), u(rng);
    y(i, 0) = target(f(i, 0), f(i, 1));
  }
  KnnOptions o;
  o.num_features = 2;
  o.k = 5;
  const KnnRegressor model = FitKnn(f, y, o);
  int right = 0;
  RowMatrix q(1, 2);
  for (int i = 0; i < 200; ++i) {
    q << int(u(rng)) + 0.2 + 0.15 * u(rng), int(u(rng)) + 0.2 + 0.15 * u(rng);  // >= 0.2 from a cell border
    right += (model.Predict(q)(0, 0) > 0) == (target(q(0, 0), q(0, 1)) > 0);
  }
  EXPECT_GE(right, 198);
}

TEST(KnnRegressor, QueriesInChunksAgreeWithOneByOne) {
  const RowMatrix f = Random(700, 3, 5), q = Random(600, 3, 9);  // > one 256-query chunk
  RowMatrix y(700, 2);
  y.col(0) = f.col(0);
  y.col(1) = f.col(1) - f.col(2);
  const KnnRegressor model = FitKnn(f, y, KnnOptions{3, 4});
  const RowMatrix all = model.Predict(q);
  for (long i : {0L, 255L, 256L, 599L}) EXPECT_EQ(model.Predict(q.row(i)), all.row(i)) << i;
}

TEST(KnnRegressor, RoundTripIsBitExact) {
  test::TempFolder dir("knn");
  const RowMatrix f = Random(300, 4, 3);
  RowMatrix y(300, 2);
  y.col(0) = f.col(0);
  y.col(1) = f.col(3);
  const KnnRegressor model = FitKnn(f, y, KnnOptions{3, 5});
  ModelWriter w("knn_test");
  w.meta()["knn"] = model.Write(w, "knn.");
  w.Save(dir.path() / "m");
  const ModelReader r = ModelReader::Load(dir.path() / "m");
  const KnnRegressor back = KnnRegressor::Read(r, r.meta()["knn"], "knn.");
  EXPECT_EQ(back.k(), 5);
  EXPECT_EQ(back.num_features(), 3);
  EXPECT_EQ(model.Predict(f), back.Predict(f));
}

TEST(KnnRegressor, RejectsBadShapes) {
  const RowMatrix f = Random(20, 2, 1);
  EXPECT_THROW(FitKnn(f, RowMatrix(19, 2), KnnOptions{2, 3}), Error);
  EXPECT_THROW(FitKnn(f, RowMatrix(20, 2), KnnOptions{3, 3}), Error);  // 3 features asked for, 2 given
  EXPECT_THROW(FitKnn(f, RowMatrix(20, 2), KnnOptions{2, 3}).Predict(RowMatrix(4, 1)), Error);
}

}  // namespace
}  // namespace slowmark::sfa
