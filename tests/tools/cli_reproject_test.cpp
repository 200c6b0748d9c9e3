// slowmark reproject end to end: options reach the library, the output is a valid recording.
#include <gtest/gtest.h>

#include "core/recording.h"
#include "tests/core/sample_recording.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::RunSlowmark;

class CliReprojectTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_TRUE(fs::exists(testing::SlowmarkBinary())) << testing::SlowmarkBinary();
    testing::WriteSampleRecording(root_ / "in");
  }
  std::string In() const { return "--recording '" + (root_ / "in").string() + "'"; }
  std::string Out() const { return " --out '" + (root_ / "out").string() + "'"; }
};

TEST_F(CliReprojectTest, PinholeViewsPerYaw) {
  const auto r = RunSlowmark("-q reproject " + In() + Out() +
                                 " --to pinhole --fov 60 --width 48 --height 32 --yaw 0 --yaw 90",
                             root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // -q: no progress
  EXPECT_NE(r.out.find("2 views of pinhole 48x32"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truth.csv dropped"), std::string::npos) << r.out;
  const Recording out = ReadRecording(root_ / "out");
  EXPECT_EQ(out.info.camera.width, 48);
  EXPECT_NEAR(out.info.camera.fx, 24 / std::tan(30 * kPi / 180), 1e-9);
  EXPECT_TRUE(fs::exists(root_ / "out" / "views" / "1" / "000010.jpg"));
  EXPECT_EQ(out.frames.size(), 5u);
}

TEST_F(CliReprojectTest, ExistingOutputFailsWithOneLine) {
  fs::create_directories(root_ / "out");
  const auto r = RunSlowmark("-q reproject " + In() + Out(), root_);
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("the folder exists; nothing was written (--force replaces it)"), std::string::npos) << r.err;
  const auto forced = RunSlowmark("-q reproject " + In() + Out() + " --force", root_);
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
}

TEST_F(CliReprojectTest, BadOptionsAreUsageErrors) {
  EXPECT_EQ(RunSlowmark("reproject " + In() + Out() + " --to fisheye", root_).exit_code, 2);
  EXPECT_EQ(RunSlowmark("reproject " + In() + Out() + " --to pinhole --fov 190", root_).exit_code,
            2);
  EXPECT_FALSE(fs::exists(root_ / "out"));
}

}  // namespace
}  // namespace slowmark
