// The support model (issue 22): distance to the mapping views in slow-feature space, and the
// spread of the nearest views' positions.
#include "localize/support.h"

#include <gtest/gtest.h>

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

TEST(SupportModel, FarFeaturesAreLowConfidenceNearOnesAreNot) {
  const Data d = Line(500, 1);
  SupportOptions o;
  o.num_features = 2;
  const SupportModel m = SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, o);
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
  const SupportModel m = SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, o);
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
  EXPECT_THROW(SupportModel::Fit(d.features, d.thumbnails, d.positions, d.mask, o), Error);
  o.num_features = 2;
  EXPECT_THROW(SupportModel::Fit(d.features, d.thumbnails, d.positions, std::vector<bool>(50, false), o), Error);
  o.k = 0;
  EXPECT_THROW(o.Check(), Error);
  SupportThresholds t;
  t.max_spread_m = 0;
  EXPECT_THROW(t.Check(), Error);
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
