// slowmark inspect on valid and broken recordings: exit code 1 and one stderr line that
// names the file, the line and the field (issue 2, §4).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/core/sample_recording.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::Line;
using testing::ReplaceLine;
using testing::RunSlowmark;
using testing::WriteText;

class CliInspectTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_TRUE(fs::exists(testing::SlowmarkBinary())) << testing::SlowmarkBinary();
    dir_ = root_ / "rec";
    testing::WriteSampleRecording(dir_);
  }
  testing::CliResult Inspect() {
    return RunSlowmark("inspect --recording '" + dir_.string() + "'", root_);
  }
  // Expects exit 1 and exactly one stderr line containing "<file>:<line>: field '<field>'".
  void ExpectFailure(const std::string& file, int line, const std::string& field) {
    const testing::CliResult r = Inspect();
    EXPECT_EQ(r.exit_code, 1) << r.err;
    const auto lines = r.ErrLines();
    ASSERT_EQ(lines.size(), 1u) << r.err;
    const std::string where = file + ":" + std::to_string(line) + ": field '" + field + "'";
    EXPECT_NE(lines[0].find(where), std::string::npos) << lines[0] << "\nwanted: " << where;
    EXPECT_EQ(lines[0].rfind("slowmark: error: ", 0), 0u) << lines[0];
    EXPECT_EQ(r.out, "") << "nothing printed before validation succeeds";
  }
  fs::path Frames() const { return dir_ / "frames.csv"; }
  fs::path dir_;
};

TEST_F(CliInspectTest, ValidRecordingSummary) {
  const testing::CliResult r = Inspect();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("frames: 5 (ids 10..14)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration: 0.80 s"), std::string::npos) << r.out;
  // Truth moves (0.5, -0.25) per frame: 4 steps of 0.559 m.
  EXPECT_NE(r.out.find("path length: 2.24 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bounding box 2.00 x 1.00 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("camera: panorama 64x16"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odometry: yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odometry drift at the end:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zones: yes (front lawn: 3, patio: 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truth.csv: yes (5 boxes, 3 visible"), std::string::npos) << r.out;
}

TEST_F(CliInspectTest, HullAreaOfASquareTrajectory) {
  ReplaceLine(Frames(), 2, "10,0,images/000010.png,0,0,0,0,0,0,patio");
  ReplaceLine(Frames(), 3, "11,0.2,images/000011.png,3,0,0,3,0,0,patio");
  ReplaceLine(Frames(), 4, "12,0.4,images/000012.png,3,2,0,3,2,0,patio");
  ReplaceLine(Frames(), 5, "13,0.6,images/000013.png,0,2,0,0,2,0,patio");
  ReplaceLine(Frames(), 6, "14,0.8,images/000014.png,1,1,0,1,1,0,patio");
  const testing::CliResult r = Inspect();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("area covered: 6.0 m^2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odometry drift at the end: 0.000 m"), std::string::npos) << r.out;
}

TEST_F(CliInspectTest, NoTruthNoOdometry) {
  testing::SampleRecordingOptions o;
  o.truth = o.odometry = o.zones = o.truth_file = false;
  fs::remove_all(dir_);
  testing::WriteSampleRecording(dir_, o);
  const testing::CliResult r = Inspect();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("truth: no"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odometry: no"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zones: no"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truth.csv: no"), std::string::npos) << r.out;
}

TEST_F(CliInspectTest, MissingColumn) {
  WriteText(Frames(), "frame,t,image,x,y\n10,0,images/000010.png,1,2\n");
  ExpectFailure("frames.csv", 1, "yaw");
}

TEST_F(CliInspectTest, ExtraColumn) {
  ReplaceLine(Frames(), 1, Line(Frames(), 1) + ",speed");
  ExpectFailure("frames.csv", 1, "speed");
}

TEST_F(CliInspectTest, ExtraField) {
  ReplaceLine(Frames(), 3, Line(Frames(), 3) + ",1");
  ExpectFailure("frames.csv", 3, "column 11");
}

TEST_F(CliInspectTest, NonNumericValue) {
  ReplaceLine(Frames(), 4, "12,0.4,images/000012.png,two,1.5,0.2,2.02,1.52,0.22,patio");
  ExpectFailure("frames.csv", 4, "x");
}

TEST_F(CliInspectTest, NanValue) {
  ReplaceLine(Frames(), 4, "12,0.4,images/000012.png,2,1.5,0.2,2.02,NaN,0.22,patio");
  ExpectFailure("frames.csv", 4, "odom_y");
}

TEST_F(CliInspectTest, TimeNotIncreasing) {
  ReplaceLine(Frames(), 5, "13,0.3,images/000013.png,2.5,1.25,0.3,2.53,1.28,0.33,patio");
  ExpectFailure("frames.csv", 5, "t");
}

TEST_F(CliInspectTest, MissingImage) {
  fs::remove(dir_ / "images" / "000014.png");
  ExpectFailure("frames.csv", 6, "image");
}

TEST_F(CliInspectTest, CorruptImage) {
  WriteText(dir_ / "images" / "000010.png", "garbage bytes, not an image");
  ExpectFailure("frames.csv", 2, "image");
}

TEST_F(CliInspectTest, ImageSizeNotMatching) {
  cv::imwrite((dir_ / "images" / "000011.png").string(), testing::SampleImage(0, 64, 20));
  ExpectFailure("frames.csv", 3, "image");
}

TEST_F(CliInspectTest, UnknownFormatVersion) {
  std::string json = testing::ReadText(dir_ / "recording.json");
  const size_t at = json.find("\"format_version\": 1");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 19, "\"format_version\": 3");
  WriteText(dir_ / "recording.json", json);
  const long line = 1 + long(std::count(json.begin(), json.begin() + long(at), '\n'));
  ExpectFailure("recording.json", int(line), "format_version");
}

TEST_F(CliInspectTest, MalformedJson) {
  WriteText(dir_ / "recording.json",
            "{\n  \"format_version\": 1,\n  \"camera\": {\n    \"model\" \"panorama\"\n");
  ExpectFailure("recording.json", 4, "camera");  // the last complete key before the error
}

TEST_F(CliInspectTest, EmptyRecording) {
  WriteText(Frames(), Line(Frames(), 1) + "\n");
  ExpectFailure("frames.csv", 2, "frame");
}

TEST_F(CliInspectTest, BadTruthFile) {
  ReplaceLine(dir_ / "truth.csv", 2, "10,tag,3,60.00,2.00,8.00,five,1");
  ExpectFailure("truth.csv", 2, "h");
}

TEST_F(CliInspectTest, NotARecording) {
  const testing::CliResult r =
      RunSlowmark("inspect --recording '" + (root_ / "nothing").string() + "'", root_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
}

TEST_F(CliInspectTest, MissingArgumentIsAUsageError) {
  const testing::CliResult r = RunSlowmark("inspect", root_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
}

}  // namespace
}  // namespace slowmark
