#include "localize/evaluation.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark {
namespace {

Recording FourFrames() {
  Recording r;
  r.dir = "rec";
  for (long f = 0; f < 4; ++f) {
    FrameRecord fr;
    fr.frame = f;
    fr.t = f;
    fr.truth = Pose2{double(f), 0, 0};
    r.frames.push_back(fr);
  }
  return r;
}

TEST(Evaluation, MediansDetectionRatesAndCoverage) {
  const std::vector<Estimate> e = {{0, "landmark/1", 0, 1, 1}, {1, "landmark/1", 1, 3, 1}, {2, "landmark/1", 2, 0, 1},
                                   {0, "fused", 0, 0.5, 1}, {1, "fused", 1, 1, 1}, {2, "fused", 2, 0, 1},
                                   {0, "fourier-sfa", 3, 4, 1}};
  const Metrics m = Evaluate(FourFrames(), e);
  EXPECT_EQ(m.recording_frames, 4);
  EXPECT_DOUBLE_EQ(m.coverage, 0.75);
  ASSERT_EQ(m.estimators.size(), 3u);
  EXPECT_EQ(m.estimators[0].estimator, "fused");
  EXPECT_EQ(m.estimators[1].estimator, "landmark/1");
  const EstimatorMetrics* lm = m.Find("landmark/1");
  EXPECT_DOUBLE_EQ(lm->median, 1.0);  // errors 1, 3, 0
  EXPECT_NEAR(lm->mean, 4.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(lm->detection_rate, 0.75);
  EXPECT_DOUBLE_EQ(m.Find("fourier-sfa")->median, 5.0);  // (3, 4) from (0, 0)
  const std::string md = MetricsMarkdown(m);
  EXPECT_NE(md.find("| Id_1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1.00 m [75 %]"), std::string::npos) << md;
}

TEST(Evaluation, UnknownFrameNamesTheRow) {
  try {
    Evaluate(FourFrames(), {{0, "fused", 0, 0, 1}, {9, "fused", 0, 0, 1}}, "est.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("est.csv:3: field 'frame'"), std::string::npos) << e.what();
  }
}

TEST(Evaluation, Percentile) {
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4, 5}, 0.5), 3);
  EXPECT_DOUBLE_EQ(Percentile({0, 10}, 0.9), 9);
}

// Issue 24 §4: the same estimates file given twice made the coverage read 200 %.
TEST(Evaluation, DuplicateEstimatesAreRefused) {
  const std::vector<Estimate> once = {{0, "fused", 0, 0, 1}, {1, "fused", 1, 0, 1}, {1, "landmark/0", 1, 0, 1}};
  std::vector<Estimate> twice = once;
  twice.insert(twice.end(), once.begin(), once.end());
  try {
    Evaluate(FourFrames(), twice, "est.csv");
    FAIL() << "accepted duplicate rows";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("est.csv: duplicate estimate: frame 0 has two 'fused' rows (rows 1 and 4"), std::string::npos)
        << m;
    EXPECT_NE(m.find("the same estimates file given twice"), std::string::npos) << m;
  }
  EXPECT_DOUBLE_EQ(Evaluate(FourFrames(), once).coverage, 0.5);
}

}  // namespace
}  // namespace slowmark
