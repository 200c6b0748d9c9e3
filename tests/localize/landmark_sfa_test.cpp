// Landmark-SFA estimators: view normalization, the choice of network (view normalization ×
// top-layer degree) on the held-out blocks, and the estimator's model files.
#include "localize/landmark_sfa.h"
#include "core/progress.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "localize/sequences.h"
#include "sfa/regression.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark {
namespace {

using sfa::test::TempFolder;
using sfa::test::WallScene;
using sfa::test::WallViewOptions;

TEST(NormalizeView, RemovesBrightnessAndContrast) {
  const WallScene scene(WallViewOptions{});
  const cv::Mat view = scene.Render(0.2, 3.0);
  cv::Mat dim;
  view.convertTo(dim, CV_8U, 0.4, 20);  // darker, lower contrast: the same place in the evening
  const cv::Mat a = NormalizeView(view), b = NormalizeView(dim);
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 3.0);           // rounding of the dimmed copy only
  EXPECT_GT(cv::norm(view, dim, cv::NORM_INF), 50.0);     // while the raw views differ a lot
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_NEAR(mean[0], 128, 1.5);
  EXPECT_NEAR(stddev[0], 40, 2);
  // A flat view stays flat (no division by zero) and colour channels are normalized each.
  const cv::Mat flat = NormalizeView(cv::Mat(8, 8, CV_8UC1, cv::Scalar(30)));
  EXPECT_EQ(cv::countNonZero(flat != 128), 0);
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{view, dim, view}, colour);
  const cv::Mat nc = NormalizeView(colour);
  ASSERT_EQ(nc.type(), CV_8UC3);
  std::vector<cv::Mat> ch;
  cv::split(nc, ch);
  EXPECT_LE(cv::norm(ch[0], ch[1], cv::NORM_INF), 3.0);
}

// Views of a wall from a random walk (as one landmark's stream), half of them dimmed as if the
// light changed along the run.
struct Stream {
  ViewStream stream;
  RowMatrix targets;
};

Stream MakeStream(int frames) {
  WallViewOptions o;
  o.size = 16;
  o.focal = 16;
  const WallScene scene(o);
  const sfa::test::WallSequence walk = scene.Walk(frames, 5);
  Stream s;
  s.stream.landmark = 3;
  s.stream.size = 16;
  s.stream.view_w = s.stream.view_h = 40;
  for (int i = 0; i < frames; ++i) {
    s.stream.frames.push_back(i);
    s.stream.sequences.push_back(0);
    s.stream.boxes.push_back({0, 0, 40, 40});
    s.stream.scores.push_back(1);
    cv::Mat v = walk.views[size_t(i)];
    if ((i / 50) % 2 == 1) v.convertTo(v, CV_8U, 0.6, 10);
    s.stream.views.push_back(v);
  }
  s.targets = walk.positions;
  return s;
}

LandmarkSfaOptions SmallOptions() {
  LandmarkSfaOptions o;
  sfa::LayerOptions l1, l2;
  l1.field_size = 8;
  l1.stride = 4;
  l1.node.reduce_dim = 6;
  l1.node.output_dim = 6;
  l1.node.noise_std = 0.01;
  l2.field_size = 3;
  l2.stride = 1;
  l2.node.reduce_dim = 8;
  l2.node.output_dim = 6;
  l2.node.noise_std = 0.01;
  o.network.layers = {l1, l2};
  DefaultProgressOptions().quiet = true;
  o.regression.resize(1);
  o.regression[0].num_features = 6;
  o.regression[0].degree = 2;
  return o;
}

TEST(RelitView, DarkerWithAGammaChange) {
  cv::Mat ramp(1, 256, CV_8U);
  for (int v = 0; v < 256; ++v) ramp.at<uchar>(v) = uchar(v);
  const cv::Mat r = RelitView(ramp);
  EXPECT_EQ(r.at<uchar>(0), 0);
  EXPECT_EQ(r.at<uchar>(255), 178);  // 0.7 · 255 = 178.5, rounded to even
  EXPECT_EQ(r.at<uchar>(128), 63);   // 0.7 · 255 · 0.502^1.5 = 63.5: not an affine map of the ramp
  for (int v = 1; v < 256; ++v) EXPECT_GE(r.at<uchar>(v), r.at<uchar>(v - 1));
}

// The chosen network is the best of the (normalization x top degree) networks trained alone:
// by the held-out median, or with light_robust by the worse of it and the relit held-out median.
void ExpectBestOfFour(bool light_robust) {
  const Stream s = MakeStream(900);
  const std::vector<bool> mask = ValidationMask(s.stream.views.size(), SplitOptions());
  double best = 1e9;
  int best_degree = 0;
  ViewNormalization best_normalized = ViewNormalization::kNone;
  for (ViewNormalization normalize : {ViewNormalization::kNone, ViewNormalization::kGlobal})
    for (int degree : {2, 1}) {
      LandmarkSfaOptions o = SmallOptions();
      o.view_normalizations = {normalize};
      o.top_degrees = {degree};
      EstimatorReport r;
      TrainLandmarkSfa(s.stream, s.targets, mask, o, &r);
      EXPECT_EQ(r.top_degree, degree);
      EXPECT_EQ(r.view_normalization, ViewNormalizationName(normalize));
      EXPECT_GT(r.relit_validation_median, 0);
      const double score = light_robust ? std::max(r.validation_median, r.relit_validation_median) : r.validation_median;
      if (score < best) {
        best = score;
        best_degree = degree;
        best_normalized = normalize;
      }
    }
  LandmarkSfaOptions o = SmallOptions();
  o.view_normalizations = {ViewNormalization::kNone, ViewNormalization::kGlobal};
  o.light_robust = light_robust;
  EstimatorReport r;
  const LandmarkSfaEstimator est = TrainLandmarkSfa(s.stream, s.targets, mask, o, &r);
  EXPECT_DOUBLE_EQ(light_robust ? std::max(r.validation_median, r.relit_validation_median) : r.validation_median, best);
  EXPECT_EQ(r.top_degree, best_degree);
  EXPECT_EQ(r.view_normalization, ViewNormalizationName(best_normalized));
  EXPECT_EQ(est.view_normalization(), best_normalized);
  // It localizes: the held-out median is well below the walk's spread around its centre.
  const Eigen::RowVector2d centre = s.targets.colwise().mean();
  EXPECT_LT(r.validation_median, 0.5 * sfa::Median((s.targets.rowwise() - centre).rowwise().norm()));
}

TEST(LandmarkSfa, KeepsTheNetworkWithTheLowestValidationError) { ExpectBestOfFour(false); }
TEST(LandmarkSfa, LightRobustChoiceWeighsTheRelitViews) { ExpectBestOfFour(true); }

TEST(LandmarkSfa, NormalizationChoiceSurvivesSaveAndLoad) {
  const Stream s = MakeStream(600);
  const std::vector<bool> mask = ValidationMask(s.stream.views.size(), SplitOptions());
  for (ViewNormalization n : {ViewNormalization::kGlobal, ViewNormalization::kLocal}) {
    LandmarkSfaOptions o = SmallOptions();
    o.view_normalizations = {n};
    o.local_contrast_sigma = 3;
    o.top_degrees = {1};
    LandmarkSfaEstimator est = TrainLandmarkSfa(s.stream, s.targets, mask, o, nullptr);
    ASSERT_EQ(est.view_normalization(), n);
    if (n == ViewNormalization::kLocal) est.set_geometry(LandmarkGeometry{{7.25, -1.5}, 412.5, 321});
    TempFolder dir("landmark_sfa_test");
    est.Save(dir.path() / "est");
    const LandmarkSfaEstimator loaded = LandmarkSfaEstimator::Load(dir.path() / "est");
    EXPECT_EQ(loaded.view_normalization(), n);
    ASSERT_EQ(bool(loaded.geometry()), n == ViewNormalization::kLocal);  // and the geometry, where there is one
    if (loaded.geometry()) {
      EXPECT_EQ(loaded.geometry()->position_in_world, Eigen::Vector2d(7.25, -1.5));
      EXPECT_EQ(loaded.geometry()->size_px_m, 412.5);
      EXPECT_EQ(loaded.geometry()->views, 321);
    }
    if (n == ViewNormalization::kLocal) {
      EXPECT_EQ(loaded.local_contrast_sigma(), 3);
    }
    const std::vector<cv::Mat> views(s.stream.views.begin(), s.stream.views.begin() + 40);
    EXPECT_EQ(loaded.Predict(views), est.Predict(views));
    // Without normalization the same network predicts differently (the mode matters).
    LandmarkSfaEstimator raw = loaded;
    raw.set_view_normalization(ViewNormalization::kNone);
    EXPECT_GT((raw.Predict(views) - est.Predict(views)).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// A smooth change of light over the view (a gain field and an offset) barely changes the local
// contrast view, while the raw view changes by tens of grey levels; a flat view becomes 128.
TEST(LocalContrastView, CancelsASmoothChangeOfLight) {
  cv::Mat view(120, 120, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(view, cv::RNG::UNIFORM, 60, 140);
  cv::GaussianBlur(view, view, cv::Size(), 1.5);
  cv::Mat relit(view.size(), CV_8UC1);
  for (int r = 0; r < view.rows; ++r)
    for (int c = 0; c < view.cols; ++c)  // gain 1.2 at the left edge to 1.6 at the right, + 10
      relit.at<uchar>(r, c) = cv::saturate_cast<uchar>(view.at<uchar>(r, c) * (1.2 + 0.4 * c / 119.0) + 10);
  const cv::Mat a = LocalContrastView(view, 4), b = LocalContrastView(relit, 4);
  cv::Mat raw_diff, lcn_diff;
  cv::absdiff(view, relit, raw_diff);
  cv::absdiff(a, b, lcn_diff);
  EXPECT_GT(cv::mean(raw_diff)[0], 40);
  EXPECT_LT(cv::mean(lcn_diff)[0], 4);
  const cv::Mat flat = LocalContrastView(cv::Mat(120, 120, CV_8UC1, cv::Scalar(200)), 4);
  EXPECT_EQ(cv::countNonZero(flat != 128), 0);
  // Three channels are normalized each on its own; the size and type stay.
  const cv::Mat colour = LocalContrastView(cv::Mat(30, 40, CV_8UC3, cv::Scalar(10, 100, 250)), 4);
  EXPECT_EQ(colour.type(), CV_8UC3);
  EXPECT_EQ(colour.size(), cv::Size(40, 30));
}

TEST(ViewNormalization, NamesRoundTripAndBadNamesAreRefused) {
  for (ViewNormalization n : {ViewNormalization::kNone, ViewNormalization::kGlobal, ViewNormalization::kLocal})
    EXPECT_EQ(ParseViewNormalization(ViewNormalizationName(n), "x"), n);
  try {
    ParseViewNormalization("gloabl", "model.json: field 'view_normalization'");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("model.json: field 'view_normalization': expected none, global or local"),
              std::string::npos) << e.what();
  }
}

TEST(OccluderJitter, HidesABandOfTheView) {
  const cv::Mat view(60, 60, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat o = OccluderJitter(view, 5);
  EXPECT_GT(cv::countNonZero(o.reshape(1) != view.reshape(1)), 60 * 60 * 3 / 10);
  EXPECT_EQ(cv::norm(o, OccluderJitter(view, 5), cv::NORM_INF), 0);
}

// The centroid of a grey view's bright pixels, px.
cv::Point2d BrightCentroid(const cv::Mat& grey) {
  const cv::Moments m = cv::moments(grey > 128, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(CropJitter, MovesAndScalesWithinTheShare) {
  cv::Mat view(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(view, cv::Rect(40, 40, 20, 20), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(cv::norm(CropJitter(view, 0, 3), view, cv::NORM_INF), 0);
  bool moved = false;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const cv::Mat j = CropJitter(view, 0.1, seed);
    ASSERT_EQ(j.size(), view.size());
    EXPECT_EQ(cv::norm(j, CropJitter(view, 0.1, seed), cv::NORM_INF), 0);
    // The square's centre moves by at most the shift (10 px) times the scale (exp 0.1) per axis.
    const cv::Point2d c = BrightCentroid(j);
    EXPECT_LE(std::abs(c.x - 49.5), 10 * std::exp(0.1) + 0.6) << seed;
    EXPECT_LE(std::abs(c.y - 49.5), 10 * std::exp(0.1) + 0.6) << seed;
    // Its area stays within the scales' bounds: 20 px sides times exp(±0.1) each.
    const double area = cv::countNonZero(j > 128);
    EXPECT_GE(area, 400 * std::exp(-0.2) - 45) << seed;
    EXPECT_LE(area, 400 * std::exp(0.2) + 45) << seed;
    moved = moved || cv::norm(c - cv::Point2d(49.5, 49.5)) > 2;
  }
  EXPECT_TRUE(moved);
}

// Issue 22: a view unlike every mapping view is flagged low-confidence; a mapping view is not.
TEST(LandmarkSfa, ViewUnlikeTheMappingViewsIsLowConfidence) {
  const Stream s = MakeStream(600);
  const std::vector<bool> mask = ValidationMask(s.stream.views.size(), SplitOptions());
  LandmarkSfaOptions o = SmallOptions();
  o.view_normalizations = {ViewNormalization::kNone};
  o.top_degrees = {1};
  const LandmarkSfaEstimator trained = TrainLandmarkSfa(s.stream, s.targets, mask, o, nullptr);
  TempFolder dir("landmark_sfa_support_test");
  trained.Save(dir.path() / "est");
  const LandmarkSfaEstimator est = LandmarkSfaEstimator::Load(dir.path() / "est");
  ASSERT_FALSE(est.support().empty());
  std::vector<cv::Mat> views;
  for (size_t i = 0; i < s.stream.views.size(); i += 10)
    if (!mask[i]) views.push_back(s.stream.views[i]);  // training views
  const size_t training = views.size();
  cv::RNG rng(7);
  for (int i = 0; i < 10; ++i) {  // views of something else: noise, a checkerboard, a flat grey
    cv::Mat v(16, 16, CV_8UC1);
    if (i < 6) rng.fill(v, cv::RNG::UNIFORM, 0, 256);
    else if (i < 9) for (int r = 0; r < 16; ++r) for (int c = 0; c < 16; ++c) v.at<uchar>(r, c) = ((r / (i - 5) + c / (i - 5)) % 2) ? 230 : 20;
    else v.setTo(cv::Scalar(128));
    views.push_back(v);
  }
  std::vector<Support> support;
  est.Predict(views, &support);
  ASSERT_EQ(support.size(), views.size());
  int training_flagged = 0, other_flagged = 0;
  for (size_t i = 0; i < views.size(); ++i) (i < training ? training_flagged : other_flagged) += support[i].low_confidence;
  EXPECT_EQ(training_flagged, 0);
  EXPECT_EQ(other_flagged, 10);
  for (size_t i = 0; i < training; ++i) {
    EXPECT_LT(support[i].distance_ratio, 1.0) << i;
    EXPECT_LT(support[i].appearance_ratio, 1.0) << i;
  }
  // The expected error survives Save/Load, is > 0 everywhere, and is larger for the views of
  // something else than for any training view (the calibration is non-decreasing in the ratio).
  ASSERT_FALSE(est.support().calibration().empty());
  EXPECT_EQ(est.support().calibration().knots(), trained.support().calibration().knots());
  double worst_training = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_GT(support[i].expected_error_m, 0) << i;
    if (i < training) worst_training = std::max(worst_training, support[i].expected_error_m);
  }
  for (size_t i = training; i < views.size(); ++i) {
    EXPECT_GE(support[i].expected_error_m, worst_training) << i;
    EXPECT_EQ(support[i].expected_error_m, est.support().calibration().knots().back().second) << i;
  }
}

TEST(LandmarkSfa, RejectsAnEmptyNormalizationList) {
  LandmarkSfaOptions o;
  o.view_normalizations.clear();
  EXPECT_ANY_THROW(o.Check());
  o = LandmarkSfaOptions();
  o.top_degrees = {4};
  EXPECT_ANY_THROW(o.Check());
  o = LandmarkSfaOptions();
  o.local_contrast_sigma = 0.1;
  EXPECT_ANY_THROW(o.Check());
}

}  // namespace
}  // namespace slowmark
