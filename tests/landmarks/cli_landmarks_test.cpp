// `slowmark landmarks define|label|train|detect|views` end to end on a synthetic recording,
// and the bad inputs of issue 4 (one clear line, non-zero exit).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "landmarks/detections.h"
#include "landmarks/labels.h"
#include "landmarks/views.h"
#include "tests/landmarks/synthetic.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

using testing::RunSlowmark;

class CliLandmarksTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    scene_.frames = 24;
    rec_ = testing::MakeSyntheticRecording(root_ / "rec", scene_, true, 4);
    WriteAnchors(root_ / "anchors.csv", testing::SyntheticAnchors(scene_));
  }
  std::string P(const std::string& name) const { return "'" + (root_ / name).string() + "'"; }
  std::string Common() const { return " --recording " + P("rec") + " --anchors " + P("anchors.csv"); }
  testing::SyntheticScene scene_;
  Recording rec_;
};

TEST_F(CliLandmarksTest, DefineLabelTrainDetectViews) {
  const Box b = testing::TargetBox(scene_, 3);
  const std::string box = std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.w) + "," +
                          std::to_string(b.h);
  auto r = RunSlowmark("-q landmarks define" + Common() + " --anchor 4 --frame 13 --box " + box + " --name target --out " +
                           P("lm.json"),
                       root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("define: landmark 0 (target): ok"), std::string::npos) << r.out;
  // The region below the anchor is the cluttered background: whatever its verdict, --force
  // keeps it for the rest of this test, and the verdict is stored with the spec.
  r = RunSlowmark("-q landmarks define" + Common() + " --anchor 4 --offset below --size 1 --force --append --out " +
                      P("lm.json"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadLandmarks(root_ / "lm.json").back().defined.at("check").at("verdict").get<std::string>(), "");
  EXPECT_NE(r.out.find("landmark 1"), std::string::npos) << r.out;
  r = RunSlowmark("-q landmarks label" + Common() + " --landmarks " + P("lm.json") + " --out " + P("labels.csv") +
                      " --yolo " + P("yolo") + " --coco " + P("coco.json"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("label: landmark 0"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(root_ / "labels.check.json"));
  const auto labels = ReadLabels(root_ / "labels.csv");
  EXPECT_EQ(labels.size(), size_t(2 * scene_.frames));
  EXPECT_TRUE(std::filesystem::exists(root_ / "yolo" / "classes.txt"));
  EXPECT_TRUE(std::filesystem::exists(root_ / "coco.json"));
  r = RunSlowmark("-q landmarks train --recording " + P("rec") + " --labels " + P("labels.csv") + " --landmarks " +
                      P("lm.json") + " --anchors " + P("anchors.csv") + " --hard-rounds 1 --out " + P("det"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("threshold"), std::string::npos);
  EXPECT_NE(r.out.find("train: landmark 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("anchor boards hidden in " + std::to_string(scene_.frames) + " frames"), std::string::npos) << r.out;
  // Without anchors.csv and landmarks.json the boards cannot be hidden: refused, unless --keep-anchors.
  r = RunSlowmark("-q landmarks train --recording " + P("rec") + " --labels " + P("labels.csv") +
                      " --hard-rounds 1 --out " + P("det_kept"),
                  root_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--keep-anchors"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(root_ / "det_kept"));
  r = RunSlowmark("-q landmarks train --recording " + P("rec") + " --labels " + P("labels.csv") +
                      " --keep-anchors --hard-rounds 1 --out " + P("det_kept"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("anchor boards hidden"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(root_ / "det_kept" / "model.json"));
  r = RunSlowmark("-q landmarks detect --recording " + P("rec") + " --detector " + P("det") + " --out " + P("det.csv"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto detections = ReadDetections(root_ / "det.csv");
  int target_ok = 0;
  for (const DetectionRow& d : detections)
    if (d.landmark == 0) target_ok += IoU(d.box, testing::TargetBox(scene_, int(d.frame - 10)), scene_.width) >= 0.5;
  EXPECT_GE(target_ok, scene_.frames * 3 / 4);
  r = RunSlowmark("-q landmarks views --recording " + P("rec") + " --detector " + P("det") + " --detections " +
                      P("det.csv") + " --out " + P("views"),
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ViewStream s = ReadViewStream(root_ / "views", 0);
  EXPECT_EQ(s.views.size(), size_t(std::count_if(detections.begin(), detections.end(),
                                                  [](const DetectionRow& d) { return d.landmark == 0; })));
}

// Issue 22: `define --pick` under Xvfb, the box dragged with xdotool (setup.sh installs both).
// --auto --validate (issue 22 §4): the ok candidates are compared by the quick SFA validation
// and the winner's figures are stored with its spec; without truth poses --auto says it ranks
// by distinctiveness alone; --validate 0 (the default) writes what --auto always wrote.
TEST_F(CliLandmarksTest, AutoValidateRanksTheOkCandidates) {
  testing::SyntheticScene scene;
  scene.frames = 70;
  testing::MakeSyntheticRecording(root_ / "truth_rec", scene, true, 4, /*truth=*/true);
  WriteAnchors(root_ / "truth_anchors.csv", testing::SyntheticAnchors(scene));
  const std::string common = " --recording " + P("truth_rec") + " --anchors " + P("truth_anchors.csv") + " --anchor 4 --auto";
  auto r = RunSlowmark("-q landmarks define" + common + " --validate 3 --out " + P("v.json"), root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const LandmarkSpec validated = ReadLandmarks(root_ / "v.json").at(0);
  ASSERT_TRUE(validated.defined.contains("quick_validation")) << validated.defined.dump() << "\n" << r.err;
  const auto& q = validated.defined.at("quick_validation");
  EXPECT_GE(q.at("candidates").get<int>(), 2);
  EXPECT_GE(q.at("views").get<long>(), 50);
  EXPECT_NEAR(q.at("ratio").get<double>(),
              q.at("validation_median_m").get<double>() / q.at("constant_median_m").get<double>(), 1e-9);
  size_t lines = 0;
  for (size_t at = r.err.find("quick SFA validation median"); at != std::string::npos;
       at = r.err.find("quick SFA validation median", at + 1))
    ++lines;
  EXPECT_EQ(lines, size_t(q.at("candidates").get<int>())) << r.err;
  r = RunSlowmark("-q landmarks define" + common + " --out " + P("plain.json"), root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(ReadLandmarks(root_ / "plain.json").at(0).defined.contains("quick_validation"));
  r = RunSlowmark("-q landmarks define" + Common() + " --anchor 4 --auto --validate 3 --out " + P("nt.json"), root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no truth poses"), std::string::npos) << r.err;
}

TEST_F(CliLandmarksTest, PickWritesTheDraggedBox) {
  ASSERT_EQ(std::system("command -v Xvfb >/dev/null && command -v xdotool >/dev/null"), 0)
      << "Xvfb and xdotool are needed (./setup.sh installs them)";
  const std::string display = ":" + std::to_string(70 + getpid() % 200);
  const std::string env = "DISPLAY=" + display + " XDG_RUNTIME_DIR=" + root_.string() + " ";
  ASSERT_EQ(std::system(("Xvfb " + display + " -screen 0 1280x720x24 -nolisten tcp >/dev/null 2>&1 & echo $! > '" +
                         (root_ / "xvfb.pid").string() + "'").c_str()), 0);
  struct StopXvfb {
    std::filesystem::path pid;
    ~StopXvfb() { std::system(("kill $(cat '" + pid.string() + "') 2>/dev/null").c_str()); }
  } stop{root_ / "xvfb.pid"};
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // slowmark in the background; the window shows the frame where the tag is largest.
  ASSERT_EQ(std::system(("(" + env + "'" + testing::SlowmarkBinary().string() + "' landmarks define" + Common() +
                         " --anchor 4 --pick --name picked --out " + P("picked.json") + " >" + P("pick.out") +
                         " 2>&1; echo $? > " + P("pick.code") + ") &").c_str()), 0);
  std::string window;
  for (int i = 0; i < 100 && window.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::system((env + "xdotool search --onlyvisible --name 'slowmark: drag' 2>/dev/null | head -1 > " + P("win")).c_str());
    window = testing::ReadText(root_ / "win");
    while (!window.empty() && window.back() == '\n') window.pop_back();
  }
  ASSERT_FALSE(window.empty()) << testing::ReadText(root_ / "pick.out");
  // A window is visible before selectROI listens to the mouse; on a loaded machine the drag
  // could come first. Give the event loop a moment.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const int x0 = 60, y0 = 30, x1 = 131, y1 = 77;  // the drag: a box at (60, 30) of 71 x 47 px
  const std::string drag = env + "xdotool mousemove --window " + window + " " + std::to_string(x0) + " " +
                           std::to_string(y0) + " mousedown 1 mousemove --window " + window + " 100 50 mousemove --window " +
                           window + " " + std::to_string(x1) + " " + std::to_string(y1) + " mouseup 1 && sleep 0.3 && " +
                           env + "xdotool key --window " + window + " Return";
  ASSERT_EQ(std::system(drag.c_str()), 0);
  for (int i = 0; i < 100 && !std::filesystem::exists(root_ / "pick.code"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(testing::ReadText(root_ / "pick.code"), "0\n") << testing::ReadText(root_ / "pick.out");
  const std::vector<LandmarkSpec> specs = ReadLandmarks(root_ / "picked.json");
  ASSERT_EQ(specs.size(), 1u);
  const auto box = specs[0].defined.at("box").get<std::vector<double>>();
  ASSERT_EQ(box.size(), 4u);
  EXPECT_NEAR(box[0], x0, 1.0);
  EXPECT_NEAR(box[1], y0, 1.0);
  EXPECT_NEAR(box[2], x1 - x0, 1.0);
  EXPECT_NEAR(box[3], y1 - y0, 1.0);
  // The frame is the one where the tag's detector box is largest.
  long largest = 0;
  double area = 0;
  for (const AnchorRow& a : testing::SyntheticAnchors(scene_))
    if (a.box.w * a.box.h > area) {
      area = a.box.w * a.box.h;
      largest = a.frame;
    }
  EXPECT_EQ(specs[0].defined.at("frame").get<long>(), largest);
}

TEST_F(CliLandmarksTest, PickWithoutADisplayPrintsTheCommandToUse) {
  // Whatever the environment has: no DISPLAY for this run.
  const std::string cmd = "env -u DISPLAY '" + testing::SlowmarkBinary().string() + "' landmarks define" + Common() +
                          " --anchor 4 --pick --out " + P("picked.json") + " 2>" + P("err.txt");
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string err = testing::ReadText(root_ / "err.txt");
  EXPECT_NE(err.find("needs a display"), std::string::npos) << err;
  EXPECT_NE(err.find("--frame"), std::string::npos) << err;
  EXPECT_NE(err.find("--box X,Y,W,H"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(root_ / "picked.json"));
}

TEST_F(CliLandmarksTest, BadInputGetsOneClearLine) {
  auto expect = [&](const std::string& args, const std::string& needle) {
    const auto r = RunSlowmark(args, root_);
    EXPECT_NE(r.exit_code, 0) << args;
    ASSERT_EQ(r.ErrLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  expect("landmarks define" + Common() + " --anchor 7 --offset above --out " + P("lm.json"), "unknown anchor id 7");
  expect("landmarks define" + Common() + " --anchor 4 --offset above --size 4 --out " + P("lm.json"),
         "falls outside the image in every");
  testing::WriteText(root_ / "empty.csv", "frame,landmark,x,y,w,h,source\n");
  expect("landmarks train --recording " + P("rec") + " --labels " + P("empty.csv") + " --out " + P("d"),
         "label set is empty");
  testing::WriteText(root_ / "absent.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,30,20,detector\n77,0,1,2,30,20,detector\n");
  expect("landmarks train --recording " + P("rec") + " --labels " + P("absent.csv") + " --out " + P("d"),
         "absent.csv:3: field 'frame': frame 77 is not in the recording");
  testing::WriteText(root_ / "other_anchors.csv",
                     "frame,id,x,y,w,h,source,score\n10,4,100,40,20,20,detector,90\n77,4,100,40,20,20,detector,90\n");
  expect("landmarks train --recording " + P("rec") + " --labels " + P("absent.csv") + " --anchors " +
             P("other_anchors.csv") + " --out " + P("d"),
         "absent.csv:3: field 'frame'");  // the labels are checked first
  testing::WriteText(root_ / "ok.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,30,20,detector\n");
  expect("landmarks train --recording " + P("rec") + " --labels " + P("ok.csv") + " --anchors " +
             P("other_anchors.csv") + " --out " + P("d"),
         "other_anchors.csv:3: field 'frame': frame 77 is not in the recording");
  expect("landmarks define" + Common() + " --anchor 4 --out " + P("lm.json"), "exactly one of");
  const auto help = RunSlowmark("landmarks define --help", root_);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--auto"), std::string::npos);
}

}  // namespace
}  // namespace slowmark
