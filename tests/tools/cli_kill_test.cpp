// SIGKILL at several points of simulate, label and map (issue 24 §5): every output is then either
// absent or complete, the outputs of one command are all there or none, and a rerun succeeds and
// removes what the killed run left aside.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <gtest/gtest.h>
#include <thread>

#include "core/recording.h"
#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

extern char** environ;

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;

constexpr int kFrames = 30;

class CliKillTest : public testing::TempDirTest {
 protected:
  // Starts slowmark with `args` (absolute paths), its output thrown away.
  pid_t Start(const std::vector<std::string>& args) {
    const std::string bin = fs::absolute(testing::SlowmarkBinary()).string();
    std::vector<char*> argv{const_cast<char*>(bin.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    const int spawned = posix_spawn(&pid, bin.c_str(), &actions, nullptr, argv.data(), environ);
    EXPECT_EQ(spawned, 0) << bin;
    posix_spawn_file_actions_destroy(&actions);
    return spawned == 0 ? pid : -1;
  }
  static int Wait(pid_t pid) {
    if (pid <= 0) return -1;  // the spawn failed (reported there); waitpid(-1) would reap any child
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  // Runs to the end; returns the wall time in seconds.
  double RunToEnd(const std::vector<std::string>& args) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(Wait(Start(args)), 0);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static void KillAfter(pid_t pid, double seconds) {
    // Never kill(-1, ...) or kill(0, ...): after a failed spawn that would kill every process
    // of the user, or the test's own group, not the child.
    if (pid <= 0) {
      ADD_FAILURE() << "no child to kill (the spawn failed)";
      return;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    kill(pid, SIGKILL);
    Wait(pid);
  }
  std::string P(const char* name) const { return (root_ / name).string(); }
  static std::vector<std::string> Plus(std::vector<std::string> v, const std::string& extra) {
    v.push_back(extra);
    return v;
  }
  // Names in `dir` that hold ".tmp-".
  static int Temporaries(const fs::path& dir) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
    return n;
  }
  std::vector<std::string> Simulate(const std::string& out) const {
    return {"-q", "simulate", "--scene", "small", "--samples", "1", "--width", "720", "--height", "120", "--seed", "3",
            "--frames", std::to_string(kFrames), "--out", out};
  }
};

TEST_F(CliKillTest, SimulateLabelAndMapLeaveAllOrNothing) {
  // simulate: the recording is absent or has every frame.
  const double simulate_s = RunToEnd(Simulate(P("rec")));
  for (double f : {0.15, 0.5, 0.85}) {
    SCOPED_TRACE("simulate killed at " + std::to_string(f));
    KillAfter(Start(Plus(Simulate(P("sim")), "--force")), f * simulate_s);
    if (fs::exists(root_ / "sim")) {
      EXPECT_EQ(ReadRecording(root_ / "sim").frames.size(), size_t(kFrames));
    }
  }
  EXPECT_EQ(Wait(Start(Plus(Simulate(P("sim")), "--force"))), 0);
  EXPECT_EQ(ReadRecording(root_ / "sim").frames.size(), size_t(kFrames));
  EXPECT_EQ(Temporaries(root_), 0);  // the rerun removed what the killed runs left aside

  // label: labels.csv, labels.check.json, the YOLO folder and coco.json: all or none.
  ASSERT_EQ(Wait(Start({"-q", "anchors", "--recording", P("rec"), "--out", P("anchors.csv")})), 0);
  ASSERT_EQ(Wait(Start({"-q", "landmarks", "define", "--recording", P("rec"), "--anchors", P("anchors.csv"), "--anchor",
                        "1", "--offset", "above", "--force", "--out", P("landmarks.json")})),
            0);
  const std::vector<std::string> label = {"-q", "landmarks", "label", "--recording", P("rec"), "--anchors",
                                          P("anchors.csv"), "--landmarks", P("landmarks.json"), "--out",
                                          P("labels.csv"), "--yolo", P("yolo"), "--coco", P("coco.json")};
  const double label_s = RunToEnd(label);
  const std::string labels = ReadText(root_ / "labels.csv"), coco = ReadText(root_ / "coco.json");
  ASSERT_FALSE(labels.empty());
  for (const char* f : {"labels.csv", "labels.check.json", "coco.json"}) fs::remove(root_ / f);
  fs::remove_all(root_ / "yolo");
  for (double f : {0.3, 0.6, 0.8, 0.95}) {
    SCOPED_TRACE("label killed at " + std::to_string(f));
    KillAfter(Start(Plus(label, "--force")), f * label_s);
    const int present = int(fs::exists(root_ / "labels.csv")) + int(fs::exists(root_ / "labels.check.json")) +
                        int(fs::exists(root_ / "yolo")) + int(fs::exists(root_ / "coco.json"));
    EXPECT_TRUE(present == 0 || present == 4) << present << " of the 4 outputs";
    if (present == 4) {
      EXPECT_EQ(ReadText(root_ / "labels.csv"), labels);
      EXPECT_EQ(ReadText(root_ / "coco.json"), coco);
    }
  }
  EXPECT_EQ(Wait(Start(Plus(label, "--force"))), 0);
  EXPECT_EQ(ReadText(root_ / "labels.csv"), labels);
  EXPECT_EQ(Temporaries(root_), 0);

  // Two runs at once on the same outputs, from two definitions: one run's complete set wins.
  ASSERT_EQ(Wait(Start({"-q", "landmarks", "define", "--recording", P("rec"), "--anchors", P("anchors.csv"), "--anchor",
                        "1", "--offset", "below", "--force", "--out", P("below.json")})),
            0);
  std::vector<std::string> label_below = label;
  label_below[8] = P("below.json");
  ASSERT_EQ(Wait(Start(Plus(label_below, "--force"))), 0);
  const std::string labels_below = ReadText(root_ / "labels.csv"), coco_below = ReadText(root_ / "coco.json");
  ASSERT_NE(labels_below, labels);
  for (int round = 0; round < 3; ++round) {
    const pid_t a = Start(Plus(label, "--force")), b = Start(Plus(label_below, "--force"));
    EXPECT_EQ(Wait(a), 0);
    EXPECT_EQ(Wait(b), 0);
    const std::string l = ReadText(root_ / "labels.csv"), c = ReadText(root_ / "coco.json");
    EXPECT_TRUE((l == labels && c == coco) || (l == labels_below && c == coco_below)) << "a mixed set";
  }

  // map: the model folder is absent or complete.
  const std::vector<std::string> map = {"-q", "map", "--method", "fourier-sfa", "--recording", P("rec"), "--out",
                                        P("model")};
  const double map_s = RunToEnd(map);
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root_ / "model")) files.push_back(e.path().string());
  fs::remove_all(root_ / "model");
  for (double f : {0.2, 0.6, 0.9}) {
    SCOPED_TRACE("map killed at " + std::to_string(f));
    KillAfter(Start(Plus(map, "--force")), f * map_s);
    if (!fs::exists(root_ / "model")) continue;
    for (const std::string& file : files) EXPECT_TRUE(fs::exists(file)) << file;
  }
  EXPECT_EQ(Wait(Start(Plus(map, "--force"))), 0);
  for (const std::string& file : files) EXPECT_TRUE(fs::exists(file)) << file;
  EXPECT_EQ(Temporaries(root_), 0);
}

}  // namespace
}  // namespace slowmark
