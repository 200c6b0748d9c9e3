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

}  // namespace
}  // namespace slowmark
