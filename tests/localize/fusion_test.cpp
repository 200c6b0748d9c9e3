#include "localize/fusion.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark {
namespace {

TEST(Fusion, DefaultOptionsPassCheck) { EXPECT_NO_THROW(FusionOptions().Check()); }

TEST(Fusion, WeightedAverageByInverseValidationError) {
  // Errors 0.5 m and 1.0 m: weights 2 and 1.
  const std::vector<LandmarkEstimate> e = {{0, {0, 0}, WeightFromValidationError(0.5)},
                                           {1, {3, 3}, WeightFromValidationError(1.0)}};
  const auto f = FuseWeighted(e);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->x(), 1.0, 1e-12);
  EXPECT_NEAR(f->y(), 1.0, 1e-12);
}

TEST(Fusion, NoLandmarkNoEstimate) { EXPECT_FALSE(FuseWeighted({}).has_value()); }

TEST(Fusion, PriorGatesOutliersAndFillsEmptyFrames) {
  FusionOptions o;
  o.gate_radius = 2.0;
  o.fill_from_prior = true;
  const std::vector<LandmarkEstimate> e = {{0, {1, 1}, 1}, {1, {10, 10}, 5}};
  const auto f = FuseWeighted(e, Eigen::Vector2d(0, 0), o);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->x(), 1.0, 1e-12);  // the far estimate was gated out despite its weight
  const auto g = FuseWeighted({}, Eigen::Vector2d(4, 5), o);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->x(), 4);
}

TEST(Fusion, VotingPriorIsAveragedInWithItsWeight) {
  FusionOptions o;
  o.gate_radius = 5.0;
  o.fill_from_prior = true;
  o.prior_weight = 3.0;
  // Landmarks at x = 1 (weight 1) and x = 2 (weight 2), the prior at x = 0 with weight 3:
  // (1·1 + 2·2 + 3·0) / 6; the y coordinates likewise.
  const std::vector<LandmarkEstimate> e = {{0, {1, 4}, 1}, {1, {2, 1}, 2}};
  const auto f = FuseWeighted(e, Eigen::Vector2d(0, 1), o);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->x(), 5.0 / 6, 1e-12);
  EXPECT_NEAR(f->y(), (4.0 + 2.0 + 3.0) / 6, 1e-12);
  // A gated-out landmark does not vote; the prior still fills an empty frame alone.
  const auto g = FuseWeighted({{0, {20, 20}, 10}}, Eigen::Vector2d(0, 1), o);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->x(), 0, 1e-12);
  o.prior_weight = -1;
  EXPECT_THROW(FuseWeighted(e, Eigen::Vector2d(0, 1), o), Error);
}

// Issue 22: an estimate far from the others' consensus is down-weighted; unsupported estimates
// are left out where a supported one exists; disagreement and lack of support are flagged.
TEST(RobustFusion, OutlierFarFromTheConsensusIsDownWeighted) {
  const std::vector<LandmarkEstimate> e = {{0, {1, 1}, 2}, {1, {1.2, 1.1}, 2}, {2, {6, 6}, 3}};
  const auto plain = FuseWeighted(e);
  const auto f = Fuse(e);
  ASSERT_TRUE(f && plain);
  EXPECT_GT((*plain - Eigen::Vector2d(1.1, 1.05)).norm(), 2.0);  // the plain average is pulled away
  EXPECT_LT((f->position - Eigen::Vector2d(1.1, 1.05)).norm(), 0.3);
  EXPECT_NEAR(f->support, 4.0 / 7, 1e-9);  // the outlier's weight 3 of 7 disagrees
  EXPECT_TRUE(f->low_confidence);           // below min_agreement 0.6
  const auto g = Fuse({{0, {1, 1}, 3}, {1, {1.2, 1.1}, 2}, {2, {6, 6}, 1}});
  ASSERT_TRUE(g);
  EXPECT_FALSE(g->low_confidence);
  EXPECT_NEAR(g->support, 5.0 / 6, 1e-9);
}

TEST(RobustFusion, AgreeingEstimatesGiveTheWeightedAverage) {
  const std::vector<LandmarkEstimate> e = {{0, {1, 1}, 1}, {1, {1.1, 1.0}, 3}};
  const auto f = Fuse(e);
  ASSERT_TRUE(f);
  // Cauchy weights of residuals under 0.1 m differ from the raw weights by < 1 %.
  EXPECT_NEAR(f->position.x(), (1 * 1 + 3 * 1.1) / 4.0, 2e-3);
  EXPECT_DOUBLE_EQ(f->support, 1.0);
  EXPECT_FALSE(f->low_confidence);
  const auto one = Fuse({{4, {2, 3}, 2.0}});  // validation median 0.5 m: it may decide alone
  ASSERT_TRUE(one);
  EXPECT_EQ(one->position, Eigen::Vector2d(2, 3));
  EXPECT_FALSE(one->low_confidence);
  EXPECT_FALSE(Fuse({}).has_value());
}

TEST(RobustFusion, AWeakLandmarkNeverDecidesAlone) {
  // Validation medians of 2 m (weight 0.5): alone it is low-confidence; with a second agreeing
  // one of 1 m the expected error is 1 / 1.5 m, under the 1 m default.
  const auto alone = Fuse({{2, {4, 4}, 0.5}});
  ASSERT_TRUE(alone);
  EXPECT_TRUE(alone->low_confidence);
  const auto two = Fuse({{2, {4, 4}, 0.5}, {3, {4.2, 4.1}, 1.0}});
  ASSERT_TRUE(two);
  EXPECT_FALSE(two->low_confidence);
  FusionOptions o;
  o.max_expected_error_m = 2.5;
  EXPECT_FALSE(Fuse({{2, {4, 4}, 0.5}}, std::nullopt, o)->low_confidence);
}

// The expected error decides the confidence, the validation weight the position: a landmark of
// 2 m validation median whose view is expected 0.6 m off may decide alone; the same landmark
// expected 3 m off beside one of 1 m is low-confidence, and the position is the same either way.
TEST(RobustFusion, ExpectedErrorsDecideTheConfidenceNotThePosition) {
  const auto near = Fuse({{2, {4, 4}, 0.5, true, 0.6}});
  ASSERT_TRUE(near);
  EXPECT_FALSE(near->low_confidence);
  const auto far = Fuse({{2, {4, 4}, 0.5, true, 3.0}, {3, {4.2, 4.1}, 1.0, true, 3.0}});
  const auto unknown = Fuse({{2, {4, 4}, 0.5}, {3, {4.2, 4.1}, 1.0}});
  ASSERT_TRUE(far && unknown);
  EXPECT_TRUE(far->low_confidence);   // 1 / (1/3 + 1/3) = 1.5 m
  EXPECT_FALSE(unknown->low_confidence);
  EXPECT_EQ(far->position, unknown->position);
  EXPECT_EQ(far->support, unknown->support);
}

TEST(RobustFusion, UnsupportedEstimatesNeverDecideBesideSupportedOnes) {
  const std::vector<LandmarkEstimate> e = {{0, {1, 1}, 1, true}, {1, {5, 5}, 10, false}};
  const auto f = Fuse(e);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->position, Eigen::Vector2d(1, 1));
  EXPECT_FALSE(f->low_confidence);
  const auto g = Fuse({{1, {5, 5}, 10, false}});  // nothing supported: fused, but flagged
  ASSERT_TRUE(g);
  EXPECT_EQ(g->position, Eigen::Vector2d(5, 5));
  EXPECT_TRUE(g->low_confidence);
  EXPECT_EQ(g->support, 0);
}

TEST(RobustFusion, PriorGatesVotesAndFillsAsTheWeightedAverage) {
  FusionOptions o;
  o.gate_radius = 5.0;
  o.fill_from_prior = true;
  o.prior_weight = 3.0;
  const std::vector<LandmarkEstimate> e = {{0, {1, 4}, 1}, {1, {2, 1}, 2}};
  const auto plain = FuseWeighted(e, Eigen::Vector2d(0, 1), o);
  const auto f = Fuse({{0, {1, 1.2}, 1}, {1, {1.1, 1}, 2}}, Eigen::Vector2d(0, 1), o);
  ASSERT_TRUE(plain && f);
  EXPECT_NEAR(f->position.x(), (3 * 1.0667 + 3 * 0.0) / 6, 0.01);
  const auto filled = Fuse({{0, {20, 20}, 10}}, Eigen::Vector2d(0, 1), o);
  ASSERT_TRUE(filled);
  EXPECT_TRUE(filled->from_prior);
  EXPECT_TRUE(filled->low_confidence);
  EXPECT_EQ(filled->position, Eigen::Vector2d(0, 1));
}

}  // namespace
}  // namespace slowmark
