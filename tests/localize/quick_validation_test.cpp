// The quick SFA validation of `landmarks define --auto` (localize/quick_validation.h) on the
// synthetic recording: the views are the region's labels, the constant guess is the held-out
// median of the training views' mean, and a region without labels or truth poses is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "landmarks/labels.h"
#include "localize/estimator.h"
#include "localize/quick_validation.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"
#include "tests/localize/small_network.h"

namespace slowmark {
namespace {

class QuickValidationTest : public testing::TempDirTest {};

// A small network on 40 x 40 views, so that the test trains in about a second.
QuickValidationOptions SmallOptions() {
  QuickValidationOptions o;
  testing::UseSmallNetwork(&o.landmark);
  o.threads = 2;
  return o;
}

LandmarkSpec TargetSpec(const testing::SyntheticScene& s) {
  LandmarkSpec spec = SpecFromBoxes(testing::AnchorBox(s, 0), testing::TargetBox(s, 0), s.width);
  spec.id = 0;
  spec.anchor = 4;
  spec.name = "target";
  return spec;
}

TEST_F(QuickValidationTest, ViewsAreTheLabelsAndTheConstantGuessIsTheHeldOutMean) {
  DefaultProgressOptions().quiet = true;
  testing::SyntheticScene scene;
  scene.frames = 60;
  const Recording mapping = testing::MakeSyntheticRecording(root_ / "mapping", scene, true, 1, /*truth=*/true);
  const std::vector<AnchorRow> anchors = testing::SyntheticAnchors(scene);
  const LandmarkSpec spec = TargetSpec(scene);
  const QuickValidationOptions o = SmallOptions();
  const QuickValidation v = QuickValidate(mapping, anchors, spec, o);
  const std::vector<LabelRow> labels = GenerateLabels(mapping, anchors, {spec});
  ASSERT_EQ(v.views, long(labels.size()));
  EXPECT_GE(v.views, 50);
  // Truth x = 0.05 m per frame, y = 1 m: the constant guess of the held-out blocks, recomputed.
  RowMatrix targets(long(labels.size()), 2);
  for (size_t i = 0; i < labels.size(); ++i) targets.row(long(i)) << 0.05 * double(labels[i].frame - 10), 1.0;
  EXPECT_NEAR(v.constant_median_m, ConstantGuessMedian(targets, ValidationMask(labels.size(), o.split)), 1e-9);
  EXPECT_GT(v.constant_median_m, 0.2);
  EXPECT_TRUE(std::isfinite(v.validation_median_m));
  EXPECT_GE(v.validation_median_m, 0.0);
  EXPECT_NEAR(v.Ratio(), v.validation_median_m / v.constant_median_m, 1e-12);
  // The same input gives the same figures (the network's noise is seeded).
  const QuickValidation again = QuickValidate(mapping, anchors, spec, o);
  EXPECT_EQ(again.validation_median_m, v.validation_median_m);
}

TEST_F(QuickValidationTest, TooFewLabelsOrNoTruthIsRefused) {
  DefaultProgressOptions().quiet = true;
  testing::SyntheticScene scene;
  scene.frames = 30;
  const std::vector<AnchorRow> anchors = testing::SyntheticAnchors(scene);
  const LandmarkSpec spec = TargetSpec(scene);
  QuickValidationOptions o = SmallOptions();
  const Recording with_truth = testing::MakeSyntheticRecording(root_ / "truth", scene, true, 1, /*truth=*/true);
  o.landmark.min_views = 31;
  try {
    QuickValidate(with_truth, anchors, spec, o);
    FAIL() << "30 labels are fewer than 31";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'target'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least 31"), std::string::npos) << e.what();
  }
  o.landmark.min_views = 20;
  const Recording no_truth = testing::MakeSyntheticRecording(root_ / "no_truth", scene, true, 1, /*truth=*/false);
  try {
    QuickValidate(no_truth, anchors, spec, o);
    FAIL() << "a recording without truth poses cannot be validated";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truth pose"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slowmark
