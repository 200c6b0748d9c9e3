// The support model (issue 22): distance to the mapping views in slow-feature space, and the
// spread of the nearest views' positions.
#include "localize/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"

namespace slowmark {
namespace {

// Features that follow the position along a 10 m line (two features), with noise.
struct Data {
  sfa::RowMatrix features, positions, thumbnails;
  std::vector<bool> mask;
};

Data Line(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.05);
  Data d;
  d.features.resize(n, 2);
  d.positions.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double x = 10.0 * i / (n - 1);
    d.features.row(i) << x / 3 + noise(rng), std::sin(x) + noise(rng);
    d.positions.row(i) << x, 0;
    const int block = 10 * i / n;  // held out: blocks 2 and 7 of 10, as ValidationMask cuts them
    d.mask.push_back(block == 2 || block == 7);
  }
  d.thumbnails = d.features;  // the appearance term on the same data
  return d;
}

// A held-out error of 0.2 m for each held-out view.
Eigen::VectorXd HeldOutErrors(const Data& d, double m = 0.2) {
  return Eigen::VectorXd::Constant(long(std::count(d.mask.begin(), d.mask.end(), true)), m);
}

TEST(SupportModel, FarFeaturesAreLowConfidenceNearOnesAreNot) {
  const Data d = Line(500, 1);
  SupportOptions o;
  o.num_features = 2;
  const SupportModel m = SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, HeldOutErrors(d), o);
  EXPECT_GT(m.reference_distance(), 0);
  const std::vector<Support> own = m.Evaluate(d.features, d.thumbnails);
  for (size_t i = 0; i < own.size(); ++i) EXPECT_FALSE(own[i].low_confidence) << i;
  sfa::RowMatrix far(2, 2);
  far << 10, 10, -5, 3;
  const std::vector<Support> s = m.Evaluate(far, far);
  EXPECT_TRUE(s[0].low_confidence);
  EXPECT_TRUE(s[1].low_confidence);
  EXPECT_GT(s[0].distance_ratio, SupportThresholds().max_distance_ratio);
  EXPECT_LT(s[0].Figure(), 1.0 / SupportThresholds().max_distance_ratio);
  SupportThresholds loose;
  loose.max_distance_ratio = loose.max_appearance_ratio = 1e6;
  EXPECT_FALSE(m.Evaluate(far, far, loose)[0].low_confidence);
}

// Views that look alike but come from places far apart: the neighbours' positions spread.
TEST(SupportModel, AmbiguousFeaturesSpreadTheirNeighbours) {
  Data d = Line(400, 2);
  for (long i = 0; i < d.features.rows(); i += 2) d.positions(i, 1) = 6;  // every other view is 6 m away
  SupportOptions o;
  o.num_features = 2;
  const SupportModel m = SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, HeldOutErrors(d), o);
  const std::vector<Support> s = m.Evaluate(d.features.topRows(20), d.thumbnails.topRows(20));
  for (const Support& x : s) {
    EXPECT_GT(x.spread_m, SupportThresholds().max_spread_m);
    EXPECT_TRUE(x.low_confidence);
  }
}

TEST(SupportModel, RejectsBadShapesAndOptions) {
  const Data d = Line(50, 3);
  SupportOptions o;
  o.num_features = 3;  // more than the two columns
  EXPECT_THROW(SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, HeldOutErrors(d), o), Error);
  o.num_features = 2;
  EXPECT_THROW(SupportModel::Fit(d.features, d.thumbnails, d.positions, std::vector<bool>(50, false), HeldOutErrors(d), o), Error);
  o.k = 0;
  EXPECT_THROW(o.Check(), Error);
  SupportThresholds t;
  t.max_spread_m = 0;
  EXPECT_THROW(t.Check(), Error);
}

TEST(SupportModel, RejectsHeldOutErrorsOfAnotherCount) {
  const Data d = Line(100, 4);
  SupportOptions o;
  o.num_features = 2;
  EXPECT_THROW(SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask,
                                 Eigen::VectorXd::Constant(3, 0.2), o), Error);
}

// The held-out errors grow with the distance from the training views: a view like the mapping
// views expects the small errors, a far one the large.
TEST(SupportModel, ExpectedErrorFollowsTheHeldOutErrorsOfLikeViews) {
  const Data d = Line(600, 5);
  SupportOptions o;
  o.num_features = 2;
  std::vector<long> held;
  for (long i = 0; i < long(d.mask.size()); ++i)
    if (d.mask[size_t(i)]) held.push_back(i);
  sfa::RowMatrix shifted(long(held.size()), 2);
  Eigen::VectorXd errors(long(held.size()));
  for (size_t j = 0; j < held.size(); ++j) {
    // Push every other held-out view away from the line: its ratio and its error grow.
    const double push = (j % 2) ? 0.0 : 0.02 * double(j % 40);
    shifted.row(long(j)) = d.features.row(held[j]).array() + push;
    errors(long(j)) = 0.1 + 5.0 * push;
  }
  Data moved = d;
  for (size_t j = 0; j < held.size(); ++j) moved.features.row(held[j]) = shifted.row(long(j));
  moved.thumbnails = moved.features;
  const SupportModel m = SupportModel::Fit(moved.features, moved.thumbnails, moved.positions, moved.mask, errors, o);
  const std::vector<std::pair<double, double>>& knots = m.calibration().knots();
  ASSERT_GE(knots.size(), 2u);
  for (size_t i = 1; i < knots.size(); ++i) {
    EXPECT_GT(knots[i].first, knots[i - 1].first);
    EXPECT_GE(knots[i].second, knots[i - 1].second);
  }
  EXPECT_NEAR(knots.front().second, 0.1, 0.05);  // the unpushed half
  EXPECT_GT(knots.back().second, 0.5);
  // A training view expects the small error, a far view the largest.
  sfa::RowMatrix far(1, 2);
  far << 10, 10;
  EXPECT_NEAR(m.Evaluate(d.features.topRows(1), d.thumbnails.topRows(1))[0].expected_error_m, knots.front().second, 1e-9);
  EXPECT_NEAR(m.Evaluate(far, far)[0].expected_error_m, knots.back().second, 1e-9);
}

TEST(ErrorCalibration, BinsAreMonotoneAndInterpolated) {
  // 100 views: errors fall with the ratio for the first half (a violation to pool), then rise.
  Eigen::VectorXd r(100), e(100);
  for (int i = 0; i < 100; ++i) {
    r(i) = 0.01 * i;
    e(i) = i < 50 ? 1.0 - 0.01 * i : 0.5 + 0.02 * (i - 50);
  }
  const ErrorCalibration c = ErrorCalibration::Fit(r, e);
  const auto& k = c.knots();
  ASSERT_EQ(k.size(), 5u);  // 100 / kMinPerBin
  for (size_t i = 1; i < k.size(); ++i) EXPECT_GE(k[i].second, k[i - 1].second);
  EXPECT_NEAR(k[0].first, 0.095, 1e-9);  // median ratio of the first 20
  EXPECT_DOUBLE_EQ(c.ExpectedError(-1), k.front().second);
  EXPECT_DOUBLE_EQ(c.ExpectedError(5), k.back().second);
  const double mid = 0.5 * (k[3].first + k[4].first);
  EXPECT_NEAR(c.ExpectedError(mid), 0.5 * (k[3].second + k[4].second), 1e-12);
  // A few views: one bin.
  EXPECT_EQ(ErrorCalibration::Fit(r.head(10), e.head(10)).knots().size(), 1u);
  EXPECT_THROW(ErrorCalibration::Fit(r.head(3), e.head(4)), Error);
  Eigen::VectorXd bad = e;
  bad(7) = std::nan("");
  EXPECT_THROW(ErrorCalibration::Fit(r, bad), Error);
  EXPECT_THROW(ErrorCalibration::FromKnots({{0.5, 1.0}, {0.5, 2.0}}, "model.json"), Error);
  EXPECT_THROW(ErrorCalibration::FromKnots({}, "model.json"), Error);
  EXPECT_EQ(ErrorCalibration::FromKnots({{0.5, 1.0}, {0.7, 2.0}}, "m").ExpectedError(0.6), 1.5);
}

TEST(ViewThumbnails, IgnoreBrightnessAndContrastAndZeroAFlatView) {
  cv::Mat v(40, 40, CV_8UC1);
  cv::randu(v, 0, 200);
  cv::Mat dim;
  v.convertTo(dim, CV_8U, 0.5, 10);
  const sfa::RowMatrix t = ViewThumbnails({v, dim, cv::Mat(40, 40, CV_8UC1, cv::Scalar(90))});
  ASSERT_EQ(t.cols(), 144);
  EXPECT_LT((t.row(0) - t.row(1)).norm(), 0.1 * t.row(0).norm());
  EXPECT_NEAR(t.row(0).mean(), 0, 1e-9);
  EXPECT_EQ(t.row(2).norm(), 0);
}

}  // namespace
}  // namespace slowmark
