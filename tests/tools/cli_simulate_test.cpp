// End to end: `slowmark simulate`, `slowmark preview` and `slowmark demo` on the built binary.
#include <gtest/gtest.h>

#include "core/recording.h"
#include "core/truth.h"
#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

namespace slowmark::testing {
namespace {

class CliSimulateTest : public TempDirTest {};

const char* kSmall = "simulate --scene small --samples 1 --width 360 --height 60 --seed 3 ";

TEST_F(CliSimulateTest, WritesAValidRecordingWithTruthAndFramesLimitsIt) {
  const auto out = root_ / "rec";
  const CliResult r = RunSlowmark(std::string(kSmall) + "--frames 6 --quiet --out '" + out.string() + "'", root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ReadRecordingOptions ro;
  ro.check_truth = true;
  const Recording rec = ReadRecording(out, ro);
  ASSERT_EQ(rec.frames.size(), 6u);
  EXPECT_TRUE(rec.has_odometry);
  EXPECT_TRUE(rec.has_zones);
  EXPECT_TRUE(rec.frames[5].truth.has_value());
  EXPECT_EQ(rec.info.camera.width, 360);
  const auto truth = ReadTruth(out / "truth.csv");
  EXPECT_GE(truth.size(), 6u * 3u);  // every landmark region, at least, in every frame
  for (const char* f : {"scene.json", "map.png"}) EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  EXPECT_EQ(RunSlowmark("inspect --recording '" + out.string() + "'", root_).exit_code, 0);
}

TEST_F(CliSimulateTest, GridFramesAndPinholeViews) {
  const auto out = root_ / "grid";
  const CliResult r = RunSlowmark(std::string(kSmall) + "--trajectory grid --frames 4 --anchors off --pinhole -q --out '" +
                                      out.string() + "'", root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadRecording(out).frames.size(), 4u);
  const Recording pinhole = ReadRecording(out / "pinhole");
  EXPECT_EQ(pinhole.info.camera.type, CameraModelType::kPinhole);
  EXPECT_EQ(pinhole.frames.size(), 4u);
}

TEST_F(CliSimulateTest, RefusesToOverwriteAndLeavesNothingBehind) {
  const auto out = root_ / "rec";
  std::filesystem::create_directories(out);
  const CliResult r = RunSlowmark(std::string(kSmall) + "--frames 2 -q --out '" + out.string() + "'", root_);
  EXPECT_EQ(r.exit_code, 2);  // refused before anything runs (core/command_outputs.h)
  ASSERT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("the folder exists; nothing was written (--force replaces it)"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(out));
}

TEST_F(CliSimulateTest, BadOptionValueIsAUsageError) {
  const CliResult r = RunSlowmark("simulate --scene jungle --out '" + (root_ / "x").string() + "'", root_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(root_ / "x"));
}

TEST_F(CliSimulateTest, PreviewWritesContactSheetAndMap) {
  const auto rec = root_ / "rec";
  ASSERT_EQ(RunSlowmark(std::string(kSmall) + "--frames 3 -q --out '" + rec.string() + "'", root_).exit_code, 0);
  const CliResult r = RunSlowmark("preview --recording '" + rec.string() + "' --out '" + (root_ / "p").string() + "'", root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(root_ / "p" / "contact_sheet.png"));
  EXPECT_TRUE(std::filesystem::exists(root_ / "p" / "map.png"));
}

}  // namespace
}  // namespace slowmark::testing
