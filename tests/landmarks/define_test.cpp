// Defining landmarks (landmarks/define.h): the box, offset, random and auto modes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "landmarks/define.h"
#include "landmarks/labels.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

using testing::SyntheticScene;

using DefineTest = testing::AnchoredSceneTest;

TEST(DefineOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(RandomRegionOptions().Check());
  EXPECT_NO_THROW(AutoRegionOptions().Check());
  RandomRegionOptions r;
  r.max_size = 0.1;
  EXPECT_THROW(r.Check(), UsageError);
}

TEST_F(DefineTest, BoxModeLabelsTheDrawnRegionInEveryFrame) {
  const LandmarkSpec s = DefineFromBox(Context(), 12, testing::TargetBox(scene_, 2));
  EXPECT_EQ(s.mode, "box");
  std::vector<LabelRow> labels = GenerateLabels(rec_, anchors_, AppendSpecs({}, {s}));
  ASSERT_EQ(labels.size(), size_t(scene_.frames));
  for (const LabelRow& l : labels)
    EXPECT_GT(IoU(l.box, testing::TargetBox(scene_, int(l.frame - 10)), scene_.width), 0.95) << l.frame;
}

TEST_F(DefineTest, SeveralBoxesTakeTheMedianAndOutvoteABadOne) {
  Box bad = testing::TargetBox(scene_, 8);
  bad = {bad.x - 0.4 * bad.w, bad.y - 0.4 * bad.h, 1.8 * bad.w, 1.8 * bad.h};  // drawn far too large
  const LandmarkSpec s = DefineFromBoxes(
      Context(), {{12, testing::TargetBox(scene_, 2)}, {18, bad}, {21, testing::TargetBox(scene_, 11)}});
  EXPECT_EQ(s.mode, "box");
  ASSERT_TRUE(s.defined.contains("frames"));
  EXPECT_EQ(s.defined["frames"].size(), 3u);
  EXPECT_EQ(s.defined["anchor_boxes"].size(), 3u);
  EXPECT_NEAR(double(s.defined["size_spread"]), 1.8, 0.1);  // the bad box
  for (const LabelRow& l : GenerateLabels(rec_, anchors_, AppendSpecs({}, {s})))
    EXPECT_GT(IoU(l.box, testing::TargetBox(scene_, int(l.frame - 10)), scene_.width), 0.95) << l.frame;
  // One box alone is DefineFromBox, with its one-frame provenance.
  const LandmarkSpec one = DefineFromBoxes(Context(), {{12, testing::TargetBox(scene_, 2)}});
  const LandmarkSpec same = DefineFromBox(Context(), 12, testing::TargetBox(scene_, 2));
  EXPECT_DOUBLE_EQ(one.offset_x, same.offset_x);
  EXPECT_DOUBLE_EQ(one.height, same.height);
  EXPECT_EQ(one.defined, same.defined);
  EXPECT_NE(testing::ErrorMessageOf([&] { DefineFromBoxes(Context(), {{12, testing::TargetBox(scene_, 2)}, {500, {1, 1, 5, 5}}}); })
                .find("frame 500 is not in the recording"),
            std::string::npos);
  EXPECT_NE(testing::ErrorMessageOf([&] { DefineFromBoxes(Context(), {}); }).find("at least one box"), std::string::npos);
}

TEST_F(DefineTest, ClearErrors) {
  EXPECT_NE(testing::ErrorMessageOf([&] { DefineFromOffset(Context(9), "above", 1); }).find("unknown anchor id 9"), std::string::npos);
  EXPECT_NE(testing::ErrorMessageOf([&] { DefineFromBox(Context(), 500, {1, 1, 5, 5}); }).find("frame 500 is not in the recording"),
            std::string::npos);
  // Anchors are 17-24 px high in a 120 px image: 3 anchor boxes above is always outside.
  EXPECT_NE(testing::ErrorMessageOf([&] { DefineFromOffset(Context(), "above", 3); }).find("falls outside the image in every"),
            std::string::npos);
  LandmarkSpec far = DefineFromOffset(Context(), "left", 1);
  far.offset_y = -20;
  EXPECT_NE(testing::ErrorMessageOf([&] { GenerateLabels(rec_, anchors_, {far}); }).find("falls outside the image in every"),
            std::string::npos);
  LandmarkSpec other = far;
  other.anchor = 7;
  EXPECT_NE(testing::ErrorMessageOf([&] { GenerateLabels(rec_, anchors_, {other}); }).find("unknown anchor id 7"), std::string::npos);
}

TEST_F(DefineTest, OffsetModeIsAdjacent) {
  const LandmarkSpec s = DefineFromOffset(Context(), "left", 1.5);
  EXPECT_DOUBLE_EQ(s.offset_x, -1.25);
  EXPECT_DOUBLE_EQ(s.offset_y, 0);
  EXPECT_DOUBLE_EQ(s.width, 1.5);
}

TEST_F(DefineTest, RandomRegionsAreReproducibleAndAvoidTheAnchor) {
  RandomRegionOptions o;
  o.count = 6;
  o.random_seed = 42;
  const auto a = DefineRandom(Context(), o), b = DefineRandom(Context(), o);
  ASSERT_EQ(a.size(), 6u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].offset_x, b[k].offset_x);
    const Box anchor = anchors_[0].box;
    EXPECT_EQ(IoU(LandmarkBox(a[k], anchor, scene_.width), anchor, scene_.width), 0.0);
  }
  const auto ids = AppendSpecs({}, a);
  EXPECT_EQ(ids.back().id, 5);
}

TEST_F(DefineTest, AutoPrefersTheUniqueTargetOverRepeatedClutter) {
  // The target is left of the anchor; the clutter elsewhere is random rectangles.
  AutoRegionOptions o;
  o.sample_frames = 6;
  const AutoChoice c = DefineAuto(Context(), o);
  EXPECT_GT(c.candidates, 10);
  EXPECT_GT(c.score, 0.0);
  EXPECT_LT(c.spec.offset_x, 0) << "picked offset " << c.spec.offset_x << ", " << c.spec.offset_y;
  // A repeated pattern scores low: a periodic stripe image.
  cv::Mat stripes(120, 480, CV_8UC1);
  for (int x = 0; x < 480; ++x) stripes.col(x).setTo((x / 6) % 2 ? 200 : 40);
  EXPECT_LT(Distinctiveness(stripes, {100, 40, 24, 24}, true, 8), 0.05);
  cv::Mat unique = stripes.clone();
  cv::circle(unique, {112, 52}, 9, 120, cv::FILLED);
  EXPECT_GT(Distinctiveness(unique, {100, 40, 24, 24}, true, 8), 0.2);
}

// Issue 24: a box far outside the image is refused before any wrap (it looped forever at 1e308).
TEST_F(DefineTest, BoxesOutsideTheirRangeAreRefused) {
  for (const Box& b : {Box{1e308, 0, 10, 10}, Box{0, -1e9, 10, 10}, Box{0, 0, 1e308, 10}, Box{std::nan(""), 0, 10, 10}}) {
    try {
      DefineFromBox(Context(), 12, b);
      ADD_FAILURE() << "accepted " << b.x << "," << b.y << "," << b.w;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("--box: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace slowmark
