#include "core/model_folder.h"
#include "core/typed_arrays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "sfa/hierarchy.h"
#include "sfa/regression.h"
#include "sfa/sfa_node.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::TempFolder;

bool BitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * size_t(a.size())) == 0;
}

RowMatrix Signals(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  RowMatrix x(n, dim);
  for (int t = 0; t < n; ++t)
    for (int j = 0; j < dim; ++j) x(t, j) = std::sin(0.01 * (j + 1) * t + j) + 0.1 * normal(rng);
  return x;
}

TEST(ModelIo, LinearSfaRoundTripIsBitExact) {
  TempFolder dir("linear");
  const RowMatrix x = Signals(300, 4, 1);
  const LinearSfa sfa = FitLinearSfa({x}, {});
  sfa.Save(dir.path() / "m");
  const LinearSfa back = LinearSfa::Load(dir.path() / "m");
  EXPECT_TRUE(BitEqual(sfa.weights(), back.weights()));
  EXPECT_TRUE(BitEqual(sfa.mean(), back.mean()));
  EXPECT_TRUE(BitEqual(sfa.delta(), back.delta()));
  EXPECT_TRUE(BitEqual(sfa.Apply(x), back.Apply(x)));
}

TEST(ModelIo, SfaNodeRoundTripIsBitExact) {
  TempFolder dir("node");
  const RowMatrix x = Signals(300, 5, 2);
  SfaNodeOptions options;
  options.reduce_dim = 3;
  options.output_dim = 4;
  options.clip = 3.0;
  const SfaNode node = FitSfaNode({x}, options);
  node.Save(dir.path() / "m");
  const SfaNode back = SfaNode::Load(dir.path() / "m");
  EXPECT_EQ(back.clip(), 3.0);
  EXPECT_TRUE(BitEqual(node.Apply(x), back.Apply(x)));
  EXPECT_TRUE(BitEqual(node.slow().weights(), back.slow().weights()));
  EXPECT_TRUE(BitEqual(node.reduce().weights(), back.reduce().weights()));
}

TEST(ModelIo, RegressorRoundTripIsBitExact) {
  TempFolder dir("regressor");
  const RowMatrix f = Signals(200, 3, 3);
  RowMatrix y(200, 2);
  y.col(0) = f.col(0) + f.col(1).cwiseProduct(f.col(2));
  y.col(1) = f.col(2);
  const RidgeRegressor model = FitRidge(f, y, 3, 2, 1e-4);
  model.Save(dir.path() / "m");
  const RidgeRegressor back = RidgeRegressor::Load(dir.path() / "m");
  EXPECT_EQ(back.lambda(), 1e-4);
  EXPECT_TRUE(BitEqual(model.Predict(f), back.Predict(f)));
}

TEST(ModelIo, HierarchyRoundTripIsBitExact) {
  TempFolder dir("hierarchy");
  test::WallViewOptions wall;
  wall.size = 16;
  const test::WallScene scene(wall);
  const auto walk = scene.Walk(120, 3);
  HierarchyOptions options;
  options.input_width = options.input_height = 16;
  options.layers.resize(2);
  options.layers[0].field_size = 8;
  options.layers[0].stride = 4;
  options.layers[0].node.reduce_dim = 6;
  options.layers[0].node.output_dim = 6;
  options.layers[1].field_size = 3;
  options.layers[1].stride = 1;
  options.layers[1].node.reduce_dim = 8;
  options.layers[1].node.output_dim = 4;
  DefaultProgressOptions().quiet = true;
  const HierarchicalNetwork net = TrainHierarchy(InMemoryViews({walk.views}), options);
  net.Save(dir.path() / "m");
  const HierarchicalNetwork back = HierarchicalNetwork::Load(dir.path() / "m");
  EXPECT_EQ(back.num_layers(), 2);
  EXPECT_TRUE(BitEqual(net.Execute(walk.views), back.Execute(walk.views)));
}

// An SFA model is refused by the Load of another type, and its type is read without its arrays.
TEST(ModelIo, WrongTypeIsRejected) {
  TempFolder dir("type");
  const std::filesystem::path model = dir.path() / "m";
  LinearSfa(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Identity(3, 2), Eigen::VectorXd::Ones(2), 0).Save(model);
  EXPECT_THROW(SfaNode::Load(model), Error);
  EXPECT_EQ(PeekModelType(model), "linear_sfa");
}

}  // namespace
}  // namespace slowmark::sfa
