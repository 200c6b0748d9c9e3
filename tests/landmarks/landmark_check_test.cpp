// The region checks of `landmarks define` (issue 22): distinctiveness, the share of frames in
// the image, and parallax against the anchor's plane.
#include "landmarks/landmark_check.h"

#include <gtest/gtest.h>

#include <cmath>

#include "landmarks/define.h"
#include "landmarks/labels.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

using testing::SyntheticScene;

// The synthetic scene of tests/landmarks/synthetic.h on a striped background, with a second
// object right of the anchor that drifts against it (4 px per frame: not on the anchor's plane).
Recording MakeRecording(const std::filesystem::path& dir, const SyntheticScene& s) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(s.width, s.height, 0.5);
  RecordingWriterOptions wo;
  wo.image_extension = ".png";
  RecordingWriter writer(dir, info, wo);
  cv::Mat drifter(40, 40, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::circle(drifter, {20, 20}, 14, cv::Scalar(30, 200, 230), cv::FILLED);
  cv::rectangle(drifter, cv::Rect(8, 8, 10, 10), cv::Scalar(230, 60, 60), cv::FILLED);
  std::vector<FrameRecord> records;
  for (int k = 0; k < s.frames; ++k) {
    cv::Mat image(s.height, s.width, CV_8UC3);
    for (int x = 0; x < s.width; ++x) image.col(x).setTo((x / 5) % 2 ? cv::Scalar(200, 200, 200) : cv::Scalar(50, 50, 50));
    testing::Paint(image, testing::TargetBox(s, k), testing::TargetPattern());
    const Box anchor = testing::AnchorBox(s, k);
    testing::Paint(image, anchor, testing::AnchorPattern());
    const Box t = testing::TargetBox(s, 0);
    testing::Paint(image, {anchor.x + anchor.w + 12 + 4.0 * k, t.y, t.h, t.h}, drifter);
    FrameRecord f;
    f.frame = 10 + k;
    f.t = 0.2 * k;
    f.image = writer.WriteImage(f.frame, image);
    records.push_back(f);
  }
  writer.Commit(records, false, false);
  return ReadRecording(dir);
}

class LandmarkCheckTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    scene_.frames = 40;
    scene_.speed = 3;
    scene_.min_h = scene_.max_h = 36;
    rec_ = MakeRecording(root_ / "rec", scene_);
    anchors_ = testing::SyntheticAnchors(scene_);
  }
  LandmarkCheck CheckBox(const Box& box_in_frame_10) {
    DefineContext c{&rec_, &anchors_, 4, 0, "region", false};
    return CheckLandmarkRegion(rec_, anchors_, DefineFromBox(c, 10, box_in_frame_10));
  }
  SyntheticScene scene_;
  Recording rec_;
  std::vector<AnchorRow> anchors_;
};

TEST_F(LandmarkCheckTest, TheUniqueTargetOnTheAnchorsPlaneIsOk) {
  const LandmarkCheck c = CheckBox(testing::TargetBox(scene_, 0));
  EXPECT_TRUE(c.verdict.ok()) << c.verdict.Line("define", 0, "target");
  EXPECT_EQ(c.labelled_frames, scene_.frames);
  EXPECT_DOUBLE_EQ(c.in_image, 1.0);
  EXPECT_GT(c.distinctiveness, 0.3);
  EXPECT_GT(c.parallax_pairs, 0);
  EXPECT_LT(c.parallax, 0.1);
}

TEST_F(LandmarkCheckTest, ARepeatedTextureScoresBelowTheUniqueTarget) {
  const Box t = testing::TargetBox(scene_, 0);
  const LandmarkCheck stripes = CheckBox({t.x - 1.2 * t.w, t.y, t.w, t.h});  // plain stripes left of the target
  const LandmarkCheck target = CheckBox(t);
  EXPECT_LT(stripes.distinctiveness, 0.1);
  EXPECT_LT(stripes.distinctiveness, target.distinctiveness);
  EXPECT_EQ(stripes.verdict.level, Verdict::Level::kUnusable) << stripes.verdict.Line("define", 1, "stripes");
}

TEST_F(LandmarkCheckTest, ARegionThatMovesAgainstTheAnchorShowsParallax) {
  const Box anchor = testing::AnchorBox(scene_, 0);
  const Box t = testing::TargetBox(scene_, 0);
  const LandmarkCheck c = CheckBox({anchor.x + anchor.w + 12, t.y, t.h, t.h});  // the drifter in frame 10
  EXPECT_GT(c.parallax, LandmarkCheckOptions().weak_parallax);
  // Labelled where the anchor's plane puts it, the box soon holds the stripes behind: not ok.
  EXPECT_FALSE(c.verdict.ok()) << c.verdict.Line("define", 2, "drifter");
}

TEST_F(LandmarkCheckTest, LabelsThatFollowTheLandmarkSpreadLessThanLabelsThatDrift) {
  std::vector<LabelRow> labels;
  for (int k = 0; k < scene_.frames; ++k) {
    LabelRow on;
    on.frame = 10 + k;
    on.landmark = 1;
    on.box = testing::TargetBox(scene_, k);
    labels.push_back(on);
    LabelRow off = on;  // the same size, sliding over the stripes and the other objects
    off.landmark = 2;
    off.box.x = std::fmod(on.box.x + 31.0 * k, scene_.width - on.box.w);  // stripes in every phase
    labels.push_back(off);
  }
  const LabelCheck following = CheckLabels(rec_, labels, 1);
  const LabelCheck drifting = CheckLabels(rec_, labels, 2);
  ASSERT_EQ(following.appearance_samples, scene_.frames);
  EXPECT_LT(following.appearance_spread, 0.1);
  EXPECT_GT(drifting.appearance_spread, following.appearance_spread + 0.3);
  EXPECT_NE(following.verdict.reason.find("appearance spread"), std::string::npos);
  EXPECT_TRUE(following.ToJson().contains("appearance_spread"));
}

TEST(LandmarkCheckOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(LandmarkCheckOptions().Check());
  LandmarkCheckOptions o;
  o.weak_distinctiveness = 0.01;  // below the unusable bound
  EXPECT_ANY_THROW(o.Check());
}

}  // namespace
}  // namespace slowmark
