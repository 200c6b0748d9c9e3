// Landmark views: growing, seam-wrapped cropping, and the view stream files.
#include "landmarks/views.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/error.h"
#include "core/progress.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

class ViewsTest : public testing::TempDirTest {};

TEST(ViewOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(ViewOptions().Check());
  ViewOptions o;
  o.size = 2;
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(ExtractView, GrowsAboutTheCentreAndWrapsTheSeam) {
  cv::Mat image(120, 480, CV_8UC3);
  for (int x = 0; x < 480; ++x) image.col(x).setTo(cv::Scalar(x / 2, 255 - x / 2, 100));
  ViewOptions o;
  o.size = 40;
  o.colour = true;
  // A 10x10 box at the seam grown to 40x40: the view's left half comes from the right edge.
  const cv::Mat v = ExtractView(image, {475, 40, 10, 10}, 40, 40, true, o);
  ASSERT_EQ(v.size(), cv::Size(40, 40));
  EXPECT_EQ(v.at<cv::Vec3b>(20, 5)[0], (460 + 5) / 2);  // column 460 + 5
  EXPECT_EQ(v.at<cv::Vec3b>(20, 35)[0], (35 - 20) / 2);  // wrapped: column 15
  // Rolling the image by k columns and moving the box by k gives the same view.
  cv::Mat rolled;
  cv::hconcat(image.colRange(400, 480), image.colRange(0, 400), rolled);
  o.colour = false;
  cv::Mat a = ExtractView(image, {470, 30, 30, 20}, 60, 50, true, o);
  cv::Mat b = ExtractView(rolled, {70, 30, 30, 20}, 60, 50, true, o);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(a.channels(), 1);
  const Box vb = ViewBox({470, 30, 30, 20}, 60, 50, 480);
  EXPECT_DOUBLE_EQ(vb.x, 455);
  EXPECT_DOUBLE_EQ(vb.y, 15);
}

TEST_F(ViewsTest, StreamsRoundTripWithSequences) {
  testing::SyntheticScene s;
  s.frames = 8;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "rec", s, false, 3);
  LandmarkModel m;
  m.id = 2;
  m.name = "target";
  m.view_w = 60;
  m.view_h = 45;
  const LandmarkDetector det({}, rec.info.camera, {m});
  std::vector<DetectionRow> detections;
  for (int k : {0, 1, 2, 5, 6}) detections.push_back({10 + k, 2, testing::TargetBox(s, k), 1.0 + k});
  ViewOptions o;
  DefaultProgressOptions().quiet = true;
  const auto streams = ExtractViewStreams(rec, detections, det, o);
  ASSERT_EQ(streams.size(), 1u);
  EXPECT_EQ(streams[0].sequences, (std::vector<int>{0, 0, 0, 1, 1}));
  WriteViewStreams(root_ / "views", rec, streams);
  EXPECT_EQ(ViewStreamLandmarks(root_ / "views"), std::vector<int>{2});
  const ViewStream back = ReadViewStream(root_ / "views", 2);
  EXPECT_EQ(back.frames, (std::vector<long>{10, 11, 12, 15, 16}));
  ASSERT_EQ(back.views.size(), 5u);
  EXPECT_EQ(back.views[3].size(), cv::Size(120, 120));
  EXPECT_EQ(cv::norm(back.views[3], streams[0].views[3], cv::NORM_INF), 0);
  const auto seqs = back.Sequences();
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[1].size(), 2u);
  EXPECT_FLOAT_EQ(back.scores[4], 7.0f);
  // A truncated stream file is rejected, naming it.
  std::string bytes = ReadFile(root_ / "views" / "landmark_2.bin");
  WriteFileAtomic(root_ / "views" / "landmark_2.bin", bytes.substr(0, bytes.size() / 2));
  try {
    ReadViewStream(root_ / "views", 2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("landmark_2.bin"), std::string::npos);
  }
  // Detections of a frame the recording lacks.
  detections.push_back({99, 2, {1, 1, 5, 5}, 1});
  EXPECT_THROW(ExtractViewStreams(rec, detections, det, o), Error);
}

// Found while writing the fuzz target (tests/fuzz/crashes/model): fields of the wrong type escaped as
// nlohmann::json::type_error, and a "file" naming another path (/dev/zero) was read.
TEST_F(ViewsTest, ManifestEntriesOfTheWrongTypeOrPlaceAreErrors) {
  const std::string head =
      R"({"format": "slowmark-landmark-views", "format_version": 3, "size": 8, "channels": 1, "landmarks": )";
  const auto error_of = [&](const std::string& landmarks) {
    nlohmann::json j = nlohmann::json::parse(head + landmarks + "}");
    SealManifest(&j);  // sealed, as a faulty writer would have: the entries are what is tested
    WriteFileAtomic(root_ / "views" / "views.json", j.dump());
    try {
      ReadViewStream(root_ / "views", 0);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::filesystem::create_directories(root_ / "views");
  EXPECT_NE(error_of("[5]").find("no view stream for landmark 0"), std::string::npos) << error_of("[5]");
  // A format that is not a string (found by fuzz_model).
  WriteFileAtomic(root_ / "views" / "views.json", R"({"format": 5, "format_version": 3, "landmarks": []})");
  EXPECT_THROW(ViewStreamLandmarks(root_ / "views"), Error);
  EXPECT_NE(error_of(R"([{"id": "0"}])").find("views.json: landmark 0"), std::string::npos);
  EXPECT_NE(error_of(R"([{"id": 0, "view_box": [1, 1], "file": 3}])").find("views.json: landmark 0"),
            std::string::npos);
  EXPECT_NE(error_of(R"([{"id": 0, "view_box": [1, 1], "file": "/dev/zero"}])")
                .find("field 'file': '/dev/zero' is not a file name in the folder"),
            std::string::npos);
}

// With the anchor boards given, a mapping run's views lose the tag beside the landmark and come
// closer to those of the same scene without anchors (landmarks/anchor_boards.h).
TEST_F(ViewsTest, BoardsHiddenInViews) {
  testing::SyntheticScene s;
  s.frames = 4;
  const Recording with = testing::MakeSyntheticRecording(root_ / "with", s, true, 3);
  const Recording without = testing::MakeSyntheticRecording(root_ / "without", s, false, 3);
  LandmarkModel m;
  m.id = 0;
  m.view_w = 110;  // wide enough to hold the tag beside the target
  m.view_h = 50;
  const LandmarkDetector det({}, with.info.camera, {m});
  std::vector<DetectionRow> detections;
  for (int k = 0; k < s.frames; ++k) detections.push_back({10 + k, 0, testing::TargetBox(s, k), 1.0});
  ViewOptions o;
  DefaultProgressOptions().quiet = true;
  o.colour = true;
  const AnchorBoards boards(with, testing::SyntheticLabels(s), {}, testing::SyntheticAnchors(s), AnchorBoardOptions());
  const auto raw = ExtractViewStreams(with, detections, det, o);
  const auto hidden = ExtractViewStreams(with, detections, det, o, &boards);
  const auto clean = ExtractViewStreams(without, detections, det, o);
  for (int k = 0; k < s.frames; ++k) {
    const double raw_gap = cv::norm(raw[0].views[size_t(k)], clean[0].views[size_t(k)], cv::NORM_L1);
    const double hidden_gap = cv::norm(hidden[0].views[size_t(k)], clean[0].views[size_t(k)], cv::NORM_L1);
    EXPECT_LT(hidden_gap, 0.6 * raw_gap) << "frame " << k;
  }
}

}  // namespace
}  // namespace slowmark
