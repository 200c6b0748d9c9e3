#include "core/recording.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/core/utility.hpp>

#include "core/error.h"
#include "core/truth.h"
#include "tests/core/sample_recording.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ExpectErrorAt;
using testing::Line;
using testing::ReadText;
using testing::ReplaceLine;
using testing::SampleRecordingOptions;
using testing::WriteSampleRecording;
using testing::WriteText;

class RecordingTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    dir_ = root_ / "rec";
    frames_ = WriteSampleRecording(dir_);
  }
  fs::path Frames() const { return dir_ / "frames.csv"; }
  fs::path Json() const { return dir_ / "recording.json"; }
  void ExpectFramesError(long line, const std::string& field, const std::string& detail,
                         ReadRecordingOptions options = {}) {
    ExpectErrorAt([&] { ReadRecording(dir_, options); }, Frames().string(), line, field, detail);
  }
  void ExpectJsonError(long line, const std::string& field, const std::string& detail) {
    ExpectErrorAt([&] { ReadRecording(dir_); }, Json().string(), line, field, detail);
  }

  fs::path dir_;
  std::vector<FrameRecord> frames_;
};

// A hand-written recording.json with a known layout, for line numbers.
const char* const kJson = R"({
  "format_version": 1,
  "camera": {
    "model": "panorama",
    "width": 64,
    "height": 16,
    "vertical_fov": 1.0
  },
  "camera_in_robot": {
    "robot_from_camera": [0, 0, 1, -1, 0, 0, 0, -1, 0],
    "height": 0.3
  },
  "frame_rate": 5,
  "units": {"length": "m", "angle": "rad"},
  "source": {"tool": "hand"}
}
)";

void ExpectSamePose(const std::optional<Pose2>& a, const std::optional<Pose2>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  EXPECT_EQ(a->x, b->x);
  EXPECT_EQ(a->y, b->y);
  EXPECT_EQ(a->yaw, b->yaw);
}

TEST_F(RecordingTest, RoundTripIsExact) {
  const Recording rec = ReadRecording(dir_);
  ASSERT_EQ(rec.frames.size(), frames_.size());
  for (size_t i = 0; i < frames_.size(); ++i) {
    EXPECT_EQ(rec.frames[i].frame, frames_[i].frame);
    EXPECT_EQ(rec.frames[i].t, frames_[i].t);
    EXPECT_EQ(rec.frames[i].image, frames_[i].image);
    ExpectSamePose(rec.frames[i].truth, frames_[i].truth);
    ExpectSamePose(rec.frames[i].odom, frames_[i].odom);
    EXPECT_EQ(rec.frames[i].zone, frames_[i].zone);
  }
  EXPECT_TRUE(rec.has_odometry);
  EXPECT_TRUE(rec.has_zones);
  EXPECT_TRUE(rec.has_truth_file);
  EXPECT_EQ(rec.info.camera.ToJson(), CameraModel::Panorama(64, 16, 1.0).ToJson());
  EXPECT_TRUE(rec.info.robot_from_camera.isApprox(CameraFromRobotForward().transpose()));
  EXPECT_EQ(rec.info.source["seed"], 7);
  EXPECT_EQ(rec.frames[0].image, "images/000010.png");
  EXPECT_EQ(Line(Frames(), 1), "frame,t,image,x,y,yaw,odom_x,odom_y,odom_yaw,zone");
}

TEST_F(RecordingTest, ImagesRoundTripLosslessly) {
  const Recording rec = ReadRecording(dir_, {true, true, true});
  for (size_t i = 0; i < rec.frames.size(); ++i) {
    const cv::Mat image = rec.LoadImage(i);
    EXPECT_EQ(cv::norm(image, testing::SampleImage(int(i), 64, 16), cv::NORM_INF), 0) << i;
  }
}

TEST_F(RecordingTest, InfoRoundTripsThroughJson) {
  RecordingInfo info;
  info.camera = CameraModel::Fisheye(320, 240, 100, 101, 160.5, 119.5, {0.1, -0.02, 0.003, 0});
  info.camera_height = 0.42;
  info.frame_rate = 12.5;
  info.robot_from_camera = Eigen::Matrix3d::Identity();
  info.source = {{"tool", "x"}};
  const RecordingInfo back = RecordingInfo::FromJson(info.ToJson(), "r.json");
  EXPECT_EQ(back.ToJson(), info.ToJson());
  EXPECT_EQ(back.camera_height, 0.42);
  EXPECT_EQ(back.camera.k[1], -0.02);
}

TEST_F(RecordingTest, TruthAndOdometryMayBeAbsent) {
  SampleRecordingOptions o;
  o.truth = false;
  o.odometry = false;
  o.zones = false;
  o.truth_file = false;
  WriteSampleRecording(root_ / "bare", o);
  const Recording rec = ReadRecording(root_ / "bare");
  EXPECT_FALSE(rec.has_odometry);
  EXPECT_FALSE(rec.has_zones);
  EXPECT_FALSE(rec.has_truth_file);
  ASSERT_EQ(rec.frames.size(), 5u);
  EXPECT_FALSE(rec.frames[2].truth.has_value());
  EXPECT_EQ(Line(root_ / "bare" / "frames.csv", 1), "frame,t,image,x,y,yaw");
  EXPECT_EQ(Line(root_ / "bare" / "frames.csv", 2), "10,0,images/000010.png,,,");
}

TEST_F(RecordingTest, SomeFramesWithoutTruth) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,,,,,,,patio");
  const Recording rec = ReadRecording(dir_);
  EXPECT_FALSE(rec.frames[1].truth.has_value());
  EXPECT_FALSE(rec.frames[1].odom.has_value());
  EXPECT_TRUE(rec.frames[2].truth.has_value());
}

TEST_F(RecordingTest, HandWrittenJsonIsAccepted) {
  WriteText(Json(), kJson);
  const Recording rec = ReadRecording(dir_);
  EXPECT_EQ(rec.info.source["tool"], "hand");
  EXPECT_EQ(rec.info.frame_rate, 5);
}

// --- frames.csv ------------------------------------------------------------------------

TEST_F(RecordingTest, MissingColumn) {
  WriteText(Frames(), "frame,t,image,x,y\n10,0,images/000010.png,1,2\n");
  ExpectFramesError(1, "yaw", "missing column");
}

TEST_F(RecordingTest, MissingColumnInTheMiddle) {
  WriteText(Frames(), "frame,t,x,y,yaw\n10,0,1,2,0\n");
  ExpectFramesError(1, "image", "missing column");
}

TEST_F(RecordingTest, ExtraColumnInHeader) {
  ReplaceLine(Frames(), 1, "frame,t,image,x,y,yaw,odom_x,odom_y,odom_yaw,zone,speed");
  ExpectFramesError(1, "speed", "unknown or extra column");
}

TEST_F(RecordingTest, ColumnsOutOfOrder) {
  ReplaceLine(Frames(), 1, "frame,t,image,y,x,yaw,odom_x,odom_y,odom_yaw,zone");
  ExpectFramesError(1, "y", "out of order");
}

TEST_F(RecordingTest, ExtraFieldInRow) {
  ReplaceLine(Frames(), 4, Line(Frames(), 4) + ",7");
  ExpectFramesError(4, "column 11", "extra field");
}

TEST_F(RecordingTest, MissingFieldInRow) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1.5,1.75,0.1,1.51,1.76,0.11");
  ExpectFramesError(3, "zone", "missing field");
}

TEST_F(RecordingTest, NonNumericValue) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1.5,abc,0.1,1.51,1.76,0.11,patio");
  ExpectFramesError(3, "y", "not a number ('abc')");
}

TEST_F(RecordingTest, NonNumericFrameId) {
  ReplaceLine(Frames(), 2, "ten,0,images/000010.png,1,2,0,1,2,0,patio");
  ExpectFramesError(2, "frame", "not an integer");
}

TEST_F(RecordingTest, NanValue) {
  ReplaceLine(Frames(), 5, "13,0.6,images/000013.png,2.5,1.25,nan,2.53,1.28,0.33,patio");
  ExpectFramesError(5, "yaw", "NaN");
}

TEST_F(RecordingTest, InfiniteValue) {
  ReplaceLine(Frames(), 5, "13,0.6,images/000013.png,2.5,1.25,0.3,inf,1.28,0.33,patio");
  ExpectFramesError(5, "odom_x", "not a finite number");
}

// Issue 24 §4: finite is not enough; positions, headings and times have documented ranges
// (core/limits.h), and numbers are decimal.
TEST_F(RecordingTest, PositionOutOfRange) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1e308,1.75,0.1,1.51,1.76,0.11,patio");
  ExpectFramesError(3, "x", "out of range ('1e308'; |x| <= 10000 m");
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1.5,1.75,0.1,1.51,-10000.5,0.11,patio");
  ExpectFramesError(3, "odom_y", "out of range");
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1.5,1.75,2e6,1.51,1.76,0.11,patio");
  ExpectFramesError(3, "yaw", "out of range");
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,-10000,10000,0.1,1.51,1.76,0.11,patio");
  EXPECT_NO_THROW(ReadRecording(dir_));
}

TEST_F(RecordingTest, HexadecimalNumber) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,0x10,1.75,0.1,1.51,1.76,0.11,patio");
  ExpectFramesError(3, "x", "not a decimal number ('0x10'");
}

TEST_F(RecordingTest, UnterminatedQuoteInZone) {
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,1.5,1.75,0.1,1.51,1.76,0.11,\"patio");
  ExpectFramesError(3, "zone", "unterminated quote");
}

TEST_F(RecordingTest, PartialTruthTriplet) {
  ReplaceLine(Frames(), 4, "12,0.4,images/000012.png,2,,0.2,2.02,1.52,0.22,front lawn");
  ExpectFramesError(4, "y", "all empty or all set");
}

TEST_F(RecordingTest, TimeNotIncreasing) {
  ReplaceLine(Frames(), 4, "12,0.2,images/000012.png,2,1.5,0.2,2.02,1.52,0.22,front lawn");
  ExpectFramesError(4, "t", "time not increasing (0.2 s after 0.2 s on line 3)");
}

TEST_F(RecordingTest, TimeGoingBack) {
  ReplaceLine(Frames(), 6, "14,0.1,images/000014.png,3,1,0.4,3.04,1.04,0.44,patio");
  ExpectFramesError(6, "t", "time not increasing");
}

TEST_F(RecordingTest, FrameIdsNotIncreasing) {
  ReplaceLine(Frames(), 4, "11,0.4,images/000012.png,2,1.5,0.2,2.02,1.52,0.22,front lawn");
  ExpectFramesError(4, "frame", "frame ids must increase");
}

TEST_F(RecordingTest, MissingImage) {
  fs::remove(dir_ / "images" / "000012.png");
  ExpectFramesError(4, "image", "image missing");
}

TEST_F(RecordingTest, MissingImageIsFoundWithoutImageChecks) {
  fs::remove(dir_ / "images" / "000012.png");
  ReadRecordingOptions options;
  options.check_images = false;
  ExpectFramesError(4, "image", "image missing", options);
}

TEST_F(RecordingTest, ImagePathOutsideTheFolder) {
  ReplaceLine(Frames(), 2, "10,0,../secret.png,1,2,0,1,2,0,patio");
  ExpectFramesError(2, "image", "inside the recording folder");
}

TEST_F(RecordingTest, CorruptImage) {
  WriteText(dir_ / "images" / "000011.png", "this is not a png at all, just text bytes");
  ExpectFramesError(3, "image", "unreadable");
}

TEST_F(RecordingTest, EmptyImageFile) {
  WriteText(dir_ / "images" / "000014.png", "");
  ExpectFramesError(6, "image", "unreadable");
}

TEST_F(RecordingTest, TruncatedImageIsFoundWhenDecoding) {
  const fs::path image = dir_ / "images" / "000013.png";
  WriteText(image, ReadText(image).substr(0, 40));
  ReadRecordingOptions options;
  options.decode_images = true;
  ExpectFramesError(5, "image", "cannot be decoded", options);
}

TEST_F(RecordingTest, ImageSizeNotMatchingCamera) {
  cv::imwrite((dir_ / "images" / "000012.png").string(), testing::SampleImage(2, 32, 16));
  ExpectFramesError(4, "image", "image is 32x16 but recording.json's camera is 64x16");
}

TEST_F(RecordingTest, JpegSizeIsCheckedFromItsHeader) {
  SampleRecordingOptions o;
  o.extension = ".jpg";
  WriteSampleRecording(root_ / "jpg", o);
  EXPECT_NO_THROW(ReadRecording(root_ / "jpg"));
  cv::imwrite((root_ / "jpg" / "images" / "000011.jpg").string(), testing::SampleImage(1, 64, 17));
  ExpectErrorAt([&] { ReadRecording(root_ / "jpg"); }, (root_ / "jpg" / "frames.csv").string(),
                3, "image", "image is 64x17");
}

TEST_F(RecordingTest, EmptyRecording) {
  WriteText(Frames(), "frame,t,image,x,y,yaw,odom_x,odom_y,odom_yaw,zone\n");
  ExpectFramesError(2, "frame", "the recording is empty");
}

TEST_F(RecordingTest, EmptyFramesFile) {
  WriteText(Frames(), "");
  ExpectFramesError(1, "frame", "missing column");
}

TEST_F(RecordingTest, LoadImageNamesTheFile) {
  const Recording rec = ReadRecording(dir_);
  WriteText(dir_ / "images" / "000010.png", "broken");
  try {
    rec.LoadImage(0);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000010.png"), std::string::npos) << e.what();
  }
}

// --- recording.json --------------------------------------------------------------------

TEST_F(RecordingTest, UnknownFormatVersion) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 2, "  \"format_version\": 7,");
  ExpectJsonError(2, "format_version", "unknown format version 7");
}

TEST_F(RecordingTest, FormatVersionNotAnInteger) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 2, "  \"format_version\": \"1\",");
  ExpectJsonError(2, "format_version", "must be an integer");
}

TEST_F(RecordingTest, MalformedJson) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 6, "    \"height\": 16,,");
  ExpectJsonError(6, "height", "malformed JSON");
}

// Found by fuzzing (tests/fuzz/crashes/recording): a number beyond double's range makes
// nlohmann throw out_of_range, not parse_error; it escaped ReadRecordingInfo.
TEST_F(RecordingTest, NumberBeyondDoubleRange) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 6, "    \"height\": 1e999,");
  ExpectJsonError(6, "height", "number overflow");
}

// Found with the fuzz target's regression inputs (tests/fuzz/crashes/recording): value() threw
// nlohmann::json::type_error for a unit that is not a string.
TEST_F(RecordingTest, UnitThatIsNotAString) {
  WriteText(Json(), kJson);
  std::string text = ReadText(Json());
  const size_t at = text.find("\"m\"");
  ASSERT_NE(at, std::string::npos);
  WriteText(Json(), text.replace(at, 3, "5"));
  try {
    ReadRecording(dir_);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("units.length"), std::string::npos) << e.what();
  }
}

TEST_F(RecordingTest, TruncatedJson) {
  WriteText(Json(), std::string(kJson).substr(0, 60));
  try {
    ReadRecording(dir_);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("recording.json:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
  }
}

TEST_F(RecordingTest, MissingCameraField) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 6, "    \"hight\": 16,");
  ExpectJsonError(3, "camera.height", "missing");
}

TEST_F(RecordingTest, WrongCameraFieldType) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 5, "    \"width\": \"wide\",");
  ExpectJsonError(5, "camera.width", "must be");
}

TEST_F(RecordingTest, UnknownCameraModel) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 4, "    \"model\": \"orthographic\",");
  ExpectJsonError(4, "camera.model", "unknown camera model");
}

TEST_F(RecordingTest, NotARotation) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 10, "    \"robot_from_camera\": [0, 0, 1, -1, 0, 0, 0, 1, 0],");
  ExpectJsonError(10, "camera_in_robot.robot_from_camera", "rotation");
}

TEST_F(RecordingTest, NonPositiveFrameRate) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 13, "  \"frame_rate\": 0,");
  ExpectJsonError(13, "frame_rate", "must be > 0");
}

TEST_F(RecordingTest, WrongUnits) {
  WriteText(Json(), kJson);
  ReplaceLine(Json(), 14, "  \"units\": {\"length\": \"mm\", \"angle\": \"rad\"},");
  ExpectJsonError(14, "units.length", "must be");
}

TEST_F(RecordingTest, MissingJson) {
  fs::remove(Json());
  ExpectJsonError(1, "(document)", "missing");
}

// --- writer ----------------------------------------------------------------------------

TEST_F(RecordingTest, WriterWithoutCommitLeavesNothing) {
  {
    RecordingInfo info;
    info.camera = CameraModel::Panorama(64, 16, 1.0);
    RecordingWriter writer(root_ / "never", info);
    writer.WriteImage(0, testing::SampleImage(0, 64, 16));
    writer.WriteFile("truth.csv", "frame,kind,id,x,y,w,h,visible\n");
    EXPECT_TRUE(fs::exists(writer.temp_dir() / "images" / "000000.jpg"));
    EXPECT_NE(writer.temp_dir(), root_ / "never");
    EXPECT_EQ(writer.temp_dir().parent_path(), root_);
  }
  EXPECT_FALSE(fs::exists(root_ / "never"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"rec"});
}

TEST_F(RecordingTest, FailedCommitLeavesNothing) {
  {
    RecordingInfo info;
    info.camera = CameraModel::Panorama(64, 16, 1.0);
    RecordingWriter writer(root_ / "bad", info);
    FrameRecord f;
    f.image = writer.WriteImage(0, testing::SampleImage(0, 64, 16));
    FrameRecord g = f;  // same time: not increasing
    g.frame = 1;
    EXPECT_THROW(writer.Commit({f, g}, false, false), Error);
    EXPECT_THROW(writer.Commit({}, false, false), Error);
  }
  EXPECT_EQ(Entries(), std::vector<std::string>{"rec"});
}

TEST_F(RecordingTest, WriterRefusesExistingFolder) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  EXPECT_THROW(RecordingWriter(dir_, info), Error);
  EXPECT_NO_THROW(ReadRecording(dir_));  // untouched
}

TEST_F(RecordingTest, WriterOverwritesWhenAsked) {
  SampleRecordingOptions o;
  o.frames = 2;
  o.zones = false;
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  RecordingWriterOptions wo;
  wo.overwrite = true;
  RecordingWriter writer(dir_, info, wo);
  std::vector<FrameRecord> frames = testing::SampleFrames(o);
  for (FrameRecord& f : frames) f.image = writer.WriteImage(f.frame, testing::SampleImage(0, 64, 16));
  writer.Commit(frames, true, false);
  const Recording rec = ReadRecording(dir_);
  EXPECT_EQ(rec.frames.size(), 2u);
  EXPECT_FALSE(rec.has_truth_file);  // the old folder is gone, not merged
  EXPECT_EQ(Entries(), std::vector<std::string>{"rec"});
}

TEST_F(RecordingTest, WriterRejectsWrongImageSize) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  RecordingWriter writer(root_ / "w", info);
  EXPECT_THROW(writer.WriteImage(0, testing::SampleImage(0, 63, 16)), Error);
  EXPECT_THROW(writer.WriteImage(0, cv::Mat(16, 64, CV_32FC1, cv::Scalar(0))), Error);
}

TEST_F(RecordingTest, WriterRejectsUndeclaredOdometry) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  RecordingWriter writer(root_ / "w", info);
  FrameRecord f;
  f.image = writer.WriteImage(0, testing::SampleImage(0, 64, 16));
  f.odom = Pose2{1, 2, 3};
  EXPECT_THROW(writer.Commit({f}, false, false), Error);
  f.odom.reset();
  f.image = "images/000999.jpg";  // never written
  EXPECT_THROW(writer.Commit({f}, false, false), Error);
}

TEST_F(RecordingTest, WriterRejectsPathsOutsideTheFolder) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  RecordingWriter writer(root_ / "w", info);
  EXPECT_THROW(writer.WriteFile("../escape.txt", "x"), Error);
  EXPECT_THROW(writer.WriteFile("/tmp/escape.txt", "x"), Error);
}

TEST_F(RecordingTest, ParallelWritesAllLand) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(64, 16, 1.0);
  const fs::path out = root_ / "parallel";
  RecordingWriter writer(out, info);
  const int n = 40;
  std::vector<FrameRecord> frames(n);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      frames[size_t(i)].frame = i;
      frames[size_t(i)].t = 0.1 * i;
      frames[size_t(i)].image = writer.WriteImage(i, testing::SampleImage(i, 64, 16));
      writer.WriteImageFile("pinhole/" + std::to_string(i) + ".png", testing::SampleImage(i, 8, 8));
    }
  });
  writer.Commit(frames, false, false);
  EXPECT_EQ(ReadRecording(out).frames.size(), size_t(n));
  EXPECT_TRUE(fs::exists(out / "pinhole" / "39.png"));
}

// The one check of tables whose rows name frames (labels.csv, anchors.csv, define's frame).
TEST(RecordingFrames, FramesNotInTheRecordingAreNamed) {
  Recording r;
  r.dir = "rec";
  for (long f : {3, 5, 9}) {
    FrameRecord record;
    record.frame = f;
    r.frames.push_back(record);
  }
  EXPECT_TRUE(r.HasFrame(5));
  EXPECT_FALSE(r.HasFrame(4));
  EXPECT_EQ(FrameNotInRecording(4, r), "frame 4 is not in the recording rec");
  EXPECT_NO_THROW(CheckFramesInRecording({9, 3, 3}, "t.csv", r));
  try {
    CheckFramesInRecording({3, 5, 77}, "t.csv", r);
    FAIL() << "frame 77 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "t.csv:4: field 'frame': frame 77 is not in the recording rec");
  }
}

}  // namespace
}  // namespace slowmark
