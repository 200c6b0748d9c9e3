// `slowmark import` and `slowmark export --tum` end to end through the built binary.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/recording.h"
#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunSlowmark;
using testing::TempDirTest;
using testing::WriteText;

class CliImportTest : public TempDirTest {
 protected:
  fs::path MakeImages(int count) {
    const fs::path dir = root_ / "photos";
    fs::create_directories(dir);
    for (int i = 0; i < count; ++i) {
      cv::Mat image(30, 40, CV_8UC1, cv::Scalar(10 * i));
      cv::imwrite((dir / ("img" + std::to_string(i) + ".png")).string(), image);
    }
    return dir;
  }
  std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }
};

TEST_F(CliImportTest, HelpNamesUnitsAndExamples) {
  const auto r = RunSlowmark("import --help", root_);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"--images", "--video", "--fps", "Hz", "--camera", "pinhole:fx,fy,cx,cy",
                           "--calibration", "--height", "m", "--pitch", "degrees", "--odometry",
                           "t,x,y,yaw", "--truth-frame", "--link", "Examples"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
  const auto e = RunSlowmark("export --help", root_);
  EXPECT_EQ(e.exit_code, 0);
  EXPECT_NE(e.out.find("--tum"), std::string::npos);
}

TEST_F(CliImportTest, ImportThenExportTum) {
  const fs::path images = MakeImages(5);
  WriteText(root_ / "truth.tum", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n");
  WriteText(root_ / "odo.csv", "t,x,y,yaw\n0.1,0,0,0\n0.3,0.2,0,0\n");
  const auto r = RunSlowmark("import --images " + Q(images) + " --fps 4 --camera pinhole:40,40,19.5,14.5"
                             " --truth " + Q(root_ / "truth.tum") + " --odometry " +
                                 Q(root_ / "odo.csv") + " --link --out " + Q(root_ / "rec"),
                             root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("imported 5 of 5 input frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: 4 of 5 frames lie outside the odometry time span"), std::string::npos)
      << r.out;
  const Recording rec = ReadRecording(root_ / "rec");
  ASSERT_EQ(rec.frames.size(), 5u);
  ASSERT_TRUE(rec.frames[1].odom);  // t = 0.25
  EXPECT_NEAR(rec.frames[1].odom->x, 0.15, 1e-12);
  ASSERT_TRUE(rec.frames[2].truth);  // t = 0.5
  EXPECT_NEAR(rec.frames[2].truth->x, 0.5, 1e-12);

  WriteText(root_ / "estimates.csv",
            "frame,estimator,x,y,weight\n0,fused,0.1,0.2,1\n0,landmark/3,0.3,0.4,2\n2,fused,0.5,0.6,1\n");
  const std::string exp = "export --tum --recording " + Q(root_ / "rec") + " --estimates " +
                          Q(root_ / "estimates.csv") + " --out " + Q(root_ / "tum");
  const auto e = RunSlowmark(exp, root_);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_TRUE(fs::exists(root_ / "tum/truth.tum"));
  EXPECT_TRUE(fs::exists(root_ / "tum/odometry.tum"));
  EXPECT_TRUE(fs::exists(root_ / "tum/landmark_3.tum"));
  const std::string fused = ReadText(root_ / "tum/fused.tum");
  EXPECT_NE(fused.find("\n0 0.1 0.2 0 0 0 0 1\n0.5 0.5 0.6 0 0 0 0 1\n"), std::string::npos) << fused;
  const std::string truth = ReadText(root_ / "tum/truth.tum");
  EXPECT_NE(truth.find("\n0.25 0.25 0 0 0 0 0 1\n"), std::string::npos) << truth;

  const auto again = RunSlowmark(exp, root_);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("the folder exists; nothing was written"), std::string::npos) << again.err;
  EXPECT_EQ(RunSlowmark(exp + " --force", root_).exit_code, 0);
}

TEST_F(CliImportTest, BadInputIsOneLineNamingTheFile) {
  const fs::path images = MakeImages(3);
  cv::imwrite((images / "img1.png").string(), cv::Mat(31, 40, CV_8UC1, cv::Scalar(0)));
  const auto r = RunSlowmark("-q import --images " + Q(images) +
                                 " --fps 4 --camera pinhole:40,40,19.5,14.5 --out " + Q(root_ / "rec"),
                             root_);
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("img1.png: images of mixed size"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root_ / "rec"));

  const auto u = RunSlowmark("import --images " + Q(images) + " --camera pinhole:40,40,19.5,14.5 --out " +
                                 Q(root_ / "rec"),
                             root_);
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.err.find("--fps"), std::string::npos) << u.err;
}

}  // namespace
}  // namespace slowmark
