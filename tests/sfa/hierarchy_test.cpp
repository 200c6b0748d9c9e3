#include "sfa/hierarchy.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/progress.h"
#include "sfa/regression.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::WallScene;
using test::WallViewOptions;

LayerOptions Layer(int field, int stride, int reduce, int out, double noise = 0.05) {
  LayerOptions l;
  l.field_size = field;
  l.stride = stride;
  l.node.reduce_dim = reduce;
  l.node.output_dim = out;
  l.node.noise_std = noise;
  l.node.clip = 4.0;
  return l;
}

// A 3-layer network for 40 × 40 views: 9×9, then 4×4 fields, then one node.
HierarchyOptions SmallNetwork() {
  HierarchyOptions options;
  options.input_width = options.input_height = 40;
  options.layers = {Layer(8, 4, 12, 12), Layer(3, 2, 16, 16), Layer(4, 1, 16, 8)};
  DefaultProgressOptions().quiet = true;
  return options;
}

TEST(HierarchyOptions, DefaultsPassCheck) {
  const HierarchyOptions options;
  EXPECT_NO_THROW(options.Check());
  const auto shapes = LayerShapes(options);
  ASSERT_EQ(shapes.size(), 4u);
  EXPECT_EQ(shapes[0].out_width, 23);
  EXPECT_EQ(shapes[1].out_width, 10);
  EXPECT_EQ(shapes[2].out_width, 4);
  EXPECT_EQ(shapes[3].out_width, 1);
  EXPECT_EQ(shapes[0].input_dim(), 100);
  EXPECT_EQ(shapes[1].input_dim(), 400);
  EXPECT_EQ(shapes[3].out_channels, 16);
  EXPECT_NO_THROW(SmallNetwork().Check());
}

TEST(HierarchyOptions, RejectsFieldsThatDoNotCover) {
  HierarchyOptions options = SmallNetwork();
  options.layers[0].stride = 5;  // (40 - 8) % 5 != 0
  EXPECT_THROW(options.Check(), UsageError);
  options = SmallNetwork();
  options.input_channels = 2;
  EXPECT_THROW(options.Check(), UsageError);
  options = SmallNetwork();
  options.layers[2].field_size = 5;  // larger than the 4×4 grid
  EXPECT_THROW(options.Check(), UsageError);
}

class SmallHierarchy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    WallViewOptions wall;
    wall.size = 40;
    scene_ = new WallScene(wall);
    train_ = new test::WallSequence(scene_->Walk(2400, 11));
    test_ = new test::WallSequence(scene_->Walk(500, 12));
    net_ = new HierarchicalNetwork(TrainHierarchy(InMemoryViews({train_->views}), SmallNetwork()));
  }
  static void TearDownTestSuite() {
    delete net_;
    delete test_;
    delete train_;
    delete scene_;
  }
  static WallScene* scene_;
  static test::WallSequence* train_;
  static test::WallSequence* test_;
  static HierarchicalNetwork* net_;
};
WallScene* SmallHierarchy::scene_ = nullptr;
test::WallSequence* SmallHierarchy::train_ = nullptr;
test::WallSequence* SmallHierarchy::test_ = nullptr;
HierarchicalNetwork* SmallHierarchy::net_ = nullptr;

TEST_F(SmallHierarchy, SlowFeaturesRecoverPositionByRegression) {
  const RowMatrix train_features = net_->Execute(train_->views);
  ASSERT_EQ(train_features.cols(), 8);
  RegressionOptions options;
  options.num_features = 8;
  options.degree = 2;
  RegressionReport report;
  const RidgeRegressor regressor = TrainRegressor(train_features, train_->positions, options, &report);
  const RowMatrix estimates = regressor.Predict(net_->Execute(test_->views));
  const double median_error = Median(RowErrors(estimates, test_->positions));
  const Eigen::RowVectorXd centre = test_->positions.colwise().mean();
  const double spread = Median((test_->positions.rowwise() - centre).rowwise().norm());
  RecordProperty("median_error_m", std::to_string(median_error));
  RecordProperty("spread_m", std::to_string(spread));
  std::cout << "[ info ] test median error " << median_error << " m, spread " << spread << " m, training "
            << report.train_median_error << " m, validation " << report.validation_median_error << " m\n";
  EXPECT_LT(median_error, 0.25 * spread);
  EXPECT_LT(report.validation_median_error, 0.25 * spread);
}

TEST_F(SmallHierarchy, OutputsAreSlowAndNormalizedOnTrainingData) {
  // Training noise enters the statistics the nodes were fit to, but not execution, and
  // clipping cuts outliers: the constraints hold only approximately (exactly in LinearSfa).
  const RowMatrix y = net_->Execute(train_->views);
  EXPECT_LT(y.colwise().mean().cwiseAbs().maxCoeff(), 0.05);
  const Eigen::MatrixXd cov = test::SampleCovariance(y);
  EXPECT_LT((cov.diagonal().array() - 1.0).abs().maxCoeff(), 0.2);
  EXPECT_LT((cov - Eigen::MatrixXd(cov.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.1);
  const Eigen::VectorXd& delta = net_->node(2).delta();
  for (int j = 1; j < delta.size(); ++j) EXPECT_LE(delta(j - 1), delta(j));
}

TEST_F(SmallHierarchy, ResultsDoNotDependOnThreadsOrBatchSize) {
  const std::vector<cv::Mat> views(test_->views.begin(), test_->views.begin() + 60);
  const RowMatrix one = net_->Execute(views, 1), two = net_->Execute(views, 2);
  EXPECT_EQ(one, two);
  HierarchyOptions changed = net_->options();
  changed.batch_size = 7;
  const HierarchicalNetwork rebatched(changed, {net_->node(0), net_->node(1), net_->node(2)});
  EXPECT_LT((rebatched.Execute(views) - one).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Hierarchy, StreamingTrainingDoesNotDependOnBatchSize) {
  WallViewOptions wall;
  wall.size = 16;
  const WallScene scene(wall);
  const auto a = scene.Walk(150, 1), b = scene.Walk(100, 2);
  HierarchyOptions options;
  options.input_width = options.input_height = 16;
  options.layers = {Layer(8, 4, 6, 6), Layer(3, 1, 8, 4)};
  DefaultProgressOptions().quiet = true;
  options.batch_size = 150;
  const HierarchicalNetwork whole = TrainHierarchy(InMemoryViews({a.views, b.views}), options);
  for (int batch : {1, 17}) {
    options.batch_size = batch;
    const HierarchicalNetwork streamed = TrainHierarchy(InMemoryViews({a.views, b.views}), options);
    const double d = (streamed.Execute(b.views) - whole.Execute(b.views)).cwiseAbs().maxCoeff();
    EXPECT_LT(d, 1e-6) << "batch " << batch;
    EXPECT_LT((streamed.node(1).delta() - whole.node(1).delta()).cwiseAbs().maxCoeff(), 1e-9) << "batch " << batch;
  }
}

TEST(Hierarchy, AlternativeTopsAreTheNetworksOfTheirOptions) {
  // Networks sharing the lower layers equal the ones trained alone with each top layer.
  WallViewOptions wall;
  wall.size = 16;
  const WallScene scene(wall);
  const auto walk = scene.Walk(200, 3);
  HierarchyOptions options;
  options.input_width = options.input_height = 16;
  options.layers = {Layer(8, 4, 6, 6), Layer(3, 1, 8, 4)};
  DefaultProgressOptions().quiet = true;
  SfaNodeOptions linear = options.layers.back().node;
  linear.degree = 1;
  const std::vector<HierarchicalNetwork> tops =
      TrainHierarchyTops(InMemoryViews({walk.views}), options, {options.layers.back().node, linear});
  ASSERT_EQ(tops.size(), 2u);
  EXPECT_EQ(tops[0].options().layers.back().node.degree, 2);
  EXPECT_EQ(tops[1].options().layers.back().node.degree, 1);
  HierarchyOptions linear_options = options;
  linear_options.layers.back().node = linear;
  const HierarchicalNetwork alone2 = TrainHierarchy(InMemoryViews({walk.views}), options);
  const HierarchicalNetwork alone1 = TrainHierarchy(InMemoryViews({walk.views}), linear_options);
  EXPECT_EQ(tops[0].Execute(walk.views), alone2.Execute(walk.views));
  EXPECT_EQ(tops[1].Execute(walk.views), alone1.Execute(walk.views));
  // The two tops differ (else the choice would be void), and an empty choice is refused.
  EXPECT_GT((tops[0].Execute(walk.views) - tops[1].Execute(walk.views)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_THROW(TrainHierarchyTops(InMemoryViews({walk.views}), options, {}), UsageError);
}

TEST(Hierarchy, ColourViewsAndWrongSizes) {
  WallViewOptions wall;
  wall.size = 16;
  const WallScene scene(wall);
  const auto walk = scene.Walk(120, 5);
  std::vector<cv::Mat> colour;
  for (const auto& v : walk.views) {
    cv::Mat c;
    cv::merge(std::vector<cv::Mat>{v, 255 - v, v / 2}, c);
    colour.push_back(c);
  }
  HierarchyOptions options;
  options.input_width = options.input_height = 16;
  options.input_channels = 3;
  options.layers = {Layer(8, 4, 6, 6), Layer(3, 1, 8, 4)};
  DefaultProgressOptions().quiet = true;
  const HierarchicalNetwork net = TrainHierarchy(InMemoryViews({colour}), options);
  EXPECT_EQ(net.shapes()[0].input_dim(), 8 * 8 * 3);
  EXPECT_EQ(net.Execute(colour).rows(), 120);
  try {
    net.Execute(walk.views);  // grey views into a colour network
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("channels"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slowmark::sfa
