// Tracker gap filling on synthetic recordings (a textured square moving over a smooth
// background, also across the panorama seam) and AprilTag tracks on a small simulated one.
#include "anchors/anchor_track.h"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>
#include <random>

#include "anchors/apriltag_detector.h"
#include "core/error.h"
#include "core/recording.h"
#include "core/truth.h"
#include "core/progress.h"
#include "tests/anchors/sim_recording.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

using testing::TempDirTest;

constexpr int kWidth = 360, kHeight = 120, kSide = 24;

// The square's top-left x in frame k (moves `speed` px per frame from x0, wrapping).
double SquareX(int k, double x0, double speed) { return WrapX(x0 + speed * k, kWidth); }

cv::Mat Pattern() {
  cv::Mat pattern(kSide, kSide, CV_8UC3);
  cv::RNG rng(7);
  for (int y = 0; y < kSide; y += 4)
    for (int x = 0; x < kSide; x += 4)
      cv::rectangle(pattern, cv::Rect(x, y, 4, 4), cv::Scalar::all(rng.uniform(0, 2) ? 240 : 15), cv::FILLED);
  return pattern;
}

// Writes a panorama recording of `frames` frames with the square at SquareX(k), y = 40.
Recording MakeRecording(const std::filesystem::path& dir, int frames, double x0, double speed) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(kWidth, kHeight, 1.0);
  RecordingWriterOptions wo;
  wo.image_extension = ".png";
  RecordingWriter writer(dir, info, wo);
  const cv::Mat pattern = Pattern();
  std::vector<FrameRecord> records;
  for (int k = 0; k < frames; ++k) {
    cv::Mat image(kHeight, kWidth, CV_8UC3);
    for (int x = 0; x < kWidth; ++x) image.col(x).setTo(cv::Scalar(100 + 40 * std::sin(x * 0.05), 120, 110));
    const int sx = int(std::lround(SquareX(k, x0, speed)));
    for (int dx = 0; dx < kSide; ++dx) pattern.col(dx).copyTo(image(cv::Rect((sx + dx) % kWidth, 40, 1, kSide)));
    FrameRecord f;
    f.frame = k;
    f.t = 0.2 * k;
    f.image = writer.WriteImage(k, image);
    records.push_back(f);
  }
  writer.Commit(records, false, false);
  return ReadRecording(dir);
}

AnchorRow Detection(int k, double x0, double speed) {
  return {k, 5, {SquareX(k, x0, speed), 40, kSide, kSide}, AnchorSource::kDetector, 100};
}

AnchorTrackOptions Quiet() {
  AnchorTrackOptions o;
  DefaultProgressOptions().quiet = true;
  o.threads = 1;
  return o;
}

class AnchorTrackTest : public TempDirTest {};

TEST(AnchorTrackOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(AnchorTrackOptions().Check());
  AnchorTrackOptions o;
  o.tracker = "mosse";
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.max_gap = 0;
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(WrapX, IntoRange) {
  EXPECT_DOUBLE_EQ(WrapX(-1, 360), 359);
  EXPECT_DOUBLE_EQ(WrapX(360, 360), 0);
  EXPECT_DOUBLE_EQ(WrapX(725, 360), 5);
}

TEST_F(AnchorTrackTest, FillsAGapBetweenDetectionsCloseToTheTruth) {
  const Recording rec = MakeRecording(root_ / "rec", 12, 100, 3);
  std::vector<AnchorRow> detections = {Detection(0, 100, 3), Detection(1, 100, 3), Detection(10, 100, 3),
                                       Detection(11, 100, 3)};
  AnchorTrackOptions options = Quiet();
  options.max_extension = 0;
  AnchorTrackReport report;
  const std::vector<AnchorRow> rows = FillAnchorGaps(rec, detections, options, &report);
  EXPECT_EQ(report.detections, 4);
  EXPECT_EQ(report.tracked, 8);
  ASSERT_EQ(rows.size(), 12u);
  for (int k = 2; k < 10; ++k) {
    const AnchorRow& r = rows[size_t(k)];
    EXPECT_EQ(r.frame, k);
    EXPECT_EQ(r.source, AnchorSource::kTracker);
    EXPECT_GT(IoU(r.box, {SquareX(k, 100, 3), 40, kSide, kSide}, kWidth), 0.7) << "frame " << k;
    EXPECT_GT(r.score, 0.3);
  }
}

TEST_F(AnchorTrackTest, FollowsTheSquareAcrossTheSeam) {
  // Starts at x = 330, moves 4 px per frame: crosses the seam around frame 7.
  const Recording rec = MakeRecording(root_ / "rec", 16, 330, 4);
  const std::vector<AnchorRow> detections = {Detection(0, 330, 4), Detection(15, 330, 4)};
  const std::vector<AnchorRow> rows = FillAnchorGaps(rec, detections, Quiet());
  ASSERT_EQ(rows.size(), 16u);
  for (const AnchorRow& r : rows) {
    EXPECT_GE(r.box.x, 0);
    EXPECT_LT(r.box.x, kWidth);
    EXPECT_GT(IoU(r.box, {SquareX(int(r.frame), 330, 4), 40, kSide, kSide}, kWidth), 0.6) << "frame " << r.frame;
  }
}

TEST_F(AnchorTrackTest, DropsAFillThatDoesNotMeetTheClosingDetection) {
  const Recording rec = MakeRecording(root_ / "rec", 10, 100, 3);
  // The closing detection is far from where the square really is: both directions drift.
  std::vector<AnchorRow> detections = {Detection(0, 100, 3)};
  detections.push_back({9, 5, {250, 40, kSide, kSide}, AnchorSource::kDetector, 100});
  AnchorTrackOptions options = Quiet();
  options.max_extension = 0;
  AnchorTrackReport report;
  const std::vector<AnchorRow> rows = FillAnchorGaps(rec, detections, options, &report);
  EXPECT_EQ(rows.size(), 2u);
  EXPECT_EQ(report.fills_rejected, 2);
}

TEST_F(AnchorTrackTest, BoundsTheGapLengthAndTheExtension) {
  const Recording rec = MakeRecording(root_ / "rec", 14, 100, 2);
  const std::vector<AnchorRow> detections = {Detection(0, 100, 2), Detection(13, 100, 2)};
  AnchorTrackOptions options = Quiet();
  options.max_gap = 5;  // the 12-frame gap is too long to verify
  options.max_extension = 2;
  const std::vector<AnchorRow> rows = FillAnchorGaps(rec, detections, options);
  std::vector<long> frames;
  for (const AnchorRow& r : rows) frames.push_back(r.frame);
  EXPECT_EQ(frames, (std::vector<long>{0, 1, 2, 11, 12, 13}));
  for (const AnchorRow& r : rows) {
    if (r.source == AnchorSource::kTracker) {
      EXPECT_EQ(r.score, 0);
    }
  }
}

TEST_F(AnchorTrackTest, RejectsDetectionsOfUnknownFrames) {
  const Recording rec = MakeRecording(root_ / "rec", 3, 100, 2);
  const std::vector<AnchorRow> detections = {Detection(0, 100, 2), Detection(7, 100, 2)};
  try {
    FillAnchorGaps(rec, detections, Quiet());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 7"), std::string::npos) << e.what();
  }
}

// AprilTags on a small simulated recording: detections agree with truth.csv's tag boxes, and
// tracker rows only add frames.
TEST(AnchorTrackSim, DetectsAndTracksTheSimulatedTags) {
  const auto dir = testing::SimRecording(testing::SmallSimOptions("random", 40, true));
  const Recording rec = ReadRecording(dir);
  AnchorTrackOptions options;
  DefaultProgressOptions().quiet = true;
  AnchorTrackReport report;
  const std::vector<AnchorRow> rows = TrackAnchors(
      rec, []() { return std::make_unique<AprilTagDetector>(); }, options, &report);
  std::map<std::pair<long, int>, Box> truth;
  for (const TruthRow& t : ReadTruth(dir / "truth.csv"))
    if (t.kind == "tag") truth[{t.frame, t.id}] = t.box;
  ASSERT_GT(report.detections, 10);
  int agree = 0, detector_rows = 0;
  for (const AnchorRow& r : rows) {
    ASSERT_TRUE(truth.count({r.frame, r.id})) << "frame " << r.frame << " id " << r.id;
    if (r.source != AnchorSource::kDetector) continue;
    ++detector_rows;
    agree += IoU(r.box, truth[{r.frame, r.id}], rec.info.camera.width) >= 0.7;
  }
  EXPECT_EQ(detector_rows, report.detections);
  EXPECT_GE(agree, 0.95 * detector_rows);
  EXPECT_EQ(long(rows.size()), report.detections + report.tracked);
}

}  // namespace
}  // namespace slowmark
