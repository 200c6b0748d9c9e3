#include "localize/scaling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace slowmark {
namespace {

Recording Corridor(long frames) {
  Recording r;
  r.dir = "rec";
  for (long f = 0; f < frames; ++f) {
    FrameRecord fr;
    fr.frame = f;
    fr.t = double(f);
    fr.truth = Pose2{double(f), 0, 0};
    r.frames.push_back(fr);
  }
  return r;
}

TEST(Scaling, TwoLandmarksWithOppositeBiasesCancel) {
  // Landmark 3 is 1 m left of the truth, landmark 7 is 1 m right, same weight: alone each is
  // 1 m off, fused they are exact.
  std::vector<Estimate> e;
  for (long f = 0; f < 20; ++f) {
    e.push_back({f, "landmark/3", double(f), -1, 2});
    e.push_back({f, "landmark/7", double(f), 1, 2});
  }
  const ScalingCurve c = ComputeScaling(Corridor(20), e);
  EXPECT_EQ(c.landmark_ids, (std::vector<int>{3, 7}));
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_DOUBLE_EQ(c.points[0].median_m, 1.0);
  EXPECT_NEAR(c.points[1].median_m, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.points[1].coverage, 1.0);
}

TEST(Scaling, WeightsFollowTheRowsAndCoverageGrows) {
  // Landmark 0 (exact, weight 3) is seen in frames 0-9, landmark 1 (2 m off, weight 1) in 5-19:
  // alone they cover 50 % and 75 %; together 100 %, and where both are seen the fused error is
  // 2 * 1 / (3 + 1) = 0.5 m.
  std::vector<Estimate> e;
  for (long f = 0; f < 10; ++f) e.push_back({f, "landmark/0", double(f), 0, 3});
  for (long f = 5; f < 20; ++f) e.push_back({f, "landmark/1", double(f), 2, 1});
  ScalingOptions o;
  o.permutations = 40;
  const ScalingCurve c = ComputeScaling(Corridor(20), e, o);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_GT(c.points[0].coverage, 0.5 - 1e-12);
  EXPECT_LT(c.points[0].coverage, 0.75 + 1e-12);
  EXPECT_DOUBLE_EQ(c.points[1].coverage, 1.0);
  // k = 2: frames 0-4 exact, 5-9 at 0.5 m, 10-19 at 2 m: the median of 20 errors is 1.25 m.
  EXPECT_DOUBLE_EQ(c.points[1].median_m, 1.25);
  EXPECT_GE(c.points[0].p25_m, 0.0);
  EXPECT_LE(c.points[0].p75_m, 2.0);
  const nlohmann::json j = ScalingJson(c, o);
  EXPECT_EQ(j["permutations"], 40);
  EXPECT_EQ(j["points"][1]["landmarks"], 2);
  EXPECT_NE(ScalingMarkdown(c).find("| 2 | 1.25 m |"), std::string::npos) << ScalingMarkdown(c);
}

TEST(Scaling, MoreNoisyLandmarksLowerTheMedian) {
  // Eight landmarks, each 1 m off in directions spread by the golden angle: the median falls.
  std::vector<Estimate> e;
  for (long f = 0; f < 200; ++f)
    for (int l = 0; l < 8; ++l) {
      const double a = 2.399963 * double(f * 8 + l);  // golden-angle directions
      e.push_back({f, "landmark/" + std::to_string(l), f + std::cos(a), std::sin(a), 1});
    }
  const ScalingCurve c = ComputeScaling(Corridor(200), e);
  ASSERT_EQ(c.points.size(), 8u);
  EXPECT_NEAR(c.points[0].median_m, 1.0, 1e-9);
  EXPECT_LT(c.points[7].median_m, 0.6);
  EXPECT_LT(c.points[7].median_m, c.points[3].median_m);
  EXPECT_LT(c.points[3].median_m, c.points[0].median_m);
}

TEST(Scaling, BadInputNamesTheFile) {
  EXPECT_THROW(ComputeScaling(Corridor(3), {{0, "fused", 0, 0, 1}}, {}, "est.csv"), Error);
  try {
    ComputeScaling(Corridor(3), {{0, "landmark/0", 0, 0, 1}, {5, "landmark/0", 0, 0, 1}}, {}, "est.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("est.csv:3: field 'frame'"), std::string::npos) << e.what();
  }
  ScalingOptions o;
  o.permutations = 0;
  EXPECT_THROW(o.Check(), UsageError);
}

// Issue 24 §3: --permutations 1000000000 hung; the count has a documented maximum.
TEST(Scaling, PermutationsHaveAMaximum) {
  ScalingOptions o;
  o.permutations = 1000000000;
  EXPECT_THROW(o.Check(), UsageError);
  EXPECT_THROW(ComputeScaling(Corridor(3), {{0, "landmark/0", 0, 0, 1}}, o, "est.csv"), UsageError);
  o.permutations = 100000;
  EXPECT_NO_THROW(o.Check());
  EXPECT_NO_THROW(ScalingOptions().Check());
}

TEST(Scaling, DuplicateRowsAreRefused) {
  EXPECT_THROW(ComputeScaling(Corridor(3), {{0, "landmark/0", 0, 0, 1}, {0, "landmark/0", 0, 0, 1}}, {}, "est.csv"),
               Error);
}

}  // namespace
}  // namespace slowmark
