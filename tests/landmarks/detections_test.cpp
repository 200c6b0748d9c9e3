// Detections over a recording (DetectRecording) and detections.csv (landmarks/detections.h).
#include "landmarks/detections.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/progress.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

using testing::SyntheticScene;

class DetectionsTest : public testing::TempDirTest {
 protected:
  // A detector trained on a synthetic run of `frames` frames (anchor shown) in root_/train.
  LandmarkDetector TrainOnSyntheticRun(int frames, int hard_rounds) {
    DefaultProgressOptions().quiet = true;
    SyntheticScene train;
    train.frames = frames;
    const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
    DetectorOptions o;
    o.threads = 2;
    o.mining.frames = 20;
    o.mining.hard_rounds = hard_rounds;
    return TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
  }
};

TEST_F(DetectionsTest, CsvIsSortedAndRoundTrips) {
  const std::vector<DetectionRow> rows = {{12, 1, {812, 61.333, 48, 107.25}, 1.20346},
                                          {3, 2, {-4.5, 0, 10, 20}, -0.5},
                                          {12, 0, {1, 2, 3, 4}, 0.75}};
  WriteDetections(root_ / "d.csv", rows);
  EXPECT_EQ(testing::ReadText(root_ / "d.csv"),
            "frame,landmark,x,y,w,h,score\n"
            "3,2,-4.50,0.00,10.00,20.00,-0.5000\n"
            "12,0,1.00,2.00,3.00,4.00,0.7500\n"
            "12,1,812.00,61.33,48.00,107.25,1.2035\n");
  const std::vector<DetectionRow> back = ReadDetections(root_ / "d.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].frame, 3);
  EXPECT_EQ(back[0].landmark, 2);
  EXPECT_EQ(back[2].landmark, 1);
  EXPECT_NEAR(back[2].box.y, 61.33, 1e-9);
  EXPECT_NEAR(back[2].score, 1.2035, 1e-9);
  EXPECT_EQ(ReadDetections(root_ / "d.csv").size(), 3u);  // reading does not change the file
}

TEST_F(DetectionsTest, BadFilesNameTheLineAndField) {
  const std::string head = "frame,landmark,x,y,w,h,score\n";
  const auto error_of = [&](const std::string& name, const std::string& text) {
    testing::WriteText(root_ / name, text);
    return testing::ErrorMessageOf([&] { ReadDetections(root_ / name); });
  };
  std::string e = error_of("score.csv", head + "1,0,1,2,3,4,0.5\n2,0,1,2,3,4,high\n");
  EXPECT_NE(e.find("score.csv:3: field 'score'"), std::string::npos) << e;
  e = error_of("order.csv", head + "5,0,1,2,3,4,0.5\n2,0,1,2,3,4,0.5\n");
  EXPECT_NE(e.find("order.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("increasing (frame, landmark) order"), std::string::npos) << e;
  e = error_of("twice.csv", head + "5,1,1,2,3,4,0.5\n5,1,1,2,3,4,0.6\n");
  EXPECT_NE(e.find("duplicate landmark 1 in frame 5"), std::string::npos) << e;
  e = error_of("header.csv", "frame,landmark,x,y,w,h\n1,0,1,2,3,4\n");
  EXPECT_NE(e.find("header.csv"), std::string::npos) << e;
  EXPECT_NE(testing::ErrorMessageOf([&] { ReadDetections(root_ / "absent.csv"); }).find("absent.csv"), std::string::npos);
}

TEST_F(DetectionsTest, DetectRecordingFindsTheTargetAndAllAddsTheRest) {
  const LandmarkDetector det = TrainOnSyntheticRun(30, DetectorOptions().mining.hard_rounds);
  SyntheticScene test;
  test.frames = 10;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 7);
  DetectRecordingOptions d;
  d.threads = 2;
  const std::vector<DetectionRow> accepted = DetectRecording(test_rec, det, d);
  int found = 0;
  for (const DetectionRow& r : accepted) {
    EXPECT_GE(r.score, det.models()[0].threshold);
    found += IoU(r.box, testing::TargetBox(test, int(r.frame - test_rec.frames[0].frame)), test.width) >= 0.5;
  }
  EXPECT_GE(found, 8);
  d.all = true;
  const std::vector<DetectionRow> all = DetectRecording(test_rec, det, d);
  EXPECT_EQ(all.size(), test_rec.frames.size());  // one best box per landmark and frame
  EXPECT_GE(all.size(), accepted.size());
  for (size_t i = 1; i < all.size(); ++i) EXPECT_LT(all[i - 1].frame, all[i].frame);
  d.threads = -1;
  EXPECT_THROW(DetectRecording(test_rec, det, d), UsageError);
}

TEST_F(DetectionsTest, ACameraOtherThanTheDetectorsIsRefused) {
  const LandmarkDetector det = TrainOnSyntheticRun(12, 1);
  SyntheticScene other;
  other.frames = 2;
  other.width = SyntheticScene().width / 2;
  const Recording small = testing::MakeSyntheticRecording(root_ / "small", other, false, 3);
  const std::string e = testing::ErrorMessageOf([&] { DetectRecording(small, det, DetectRecordingOptions{}); });
  EXPECT_NE(e.find("the detector was trained on"), std::string::npos) << e;
}

}  // namespace
}  // namespace slowmark
