// Every verb's outputs, walked through the built binary (issue 24 §1): an existing output is
// refused without --force and left as it was, for files and folders alike; an output on an
// input is refused even with --force; two outputs on one path are refused. The table below must
// name every output flag that `slowmark --list-outputs` reports, so a new verb cannot skip it.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunSlowmark;
using testing::WriteText;

// verb -> output flag -> the command line, with {OUT} where the output goes. The input paths
// need not hold valid files: the outputs are checked before any input is read.
const std::map<std::string, std::map<std::string, std::string>>& Table() {
  static const std::map<std::string, std::map<std::string, std::string>> table = {
      {"simulate", {{"--out", "simulate --out {OUT}"}}},
      {"preview", {{"--out", "preview --recording rec --out {OUT}"}}},
      {"demo", {{"--out", "demo --out {OUT}"}}},
      {"map", {{"--out", "map --recording rec --out {OUT}"}}},
      {"localize", {{"--out", "localize --recording rec --model model --out {OUT}"}}},
      {"evaluate",
       {{"--out", "evaluate --recording rec --estimates e.csv --out {OUT}"},
        {"--scaling", "evaluate --recording rec --estimates e.csv --out new.json --scaling {OUT}"}}},
      {"report", {{"--out", "report --recording rec --estimates e.csv --out {OUT}"}}},
      {"reproject", {{"--out", "reproject --recording rec --out {OUT}"}}},
      {"sfa fit", {{"--out", "sfa fit --input in.csv --output-dim 1 --out {OUT}"}}},
      {"sfa apply", {{"--out", "sfa apply --model model --input in.csv --out {OUT}"}}},
      {"anchors", {{"--out", "anchors --recording rec --out {OUT}"}}},
      {"landmarks define",
       {{"--out", "landmarks define --recording rec --anchors a.csv --anchor 0 --auto --out {OUT}"}}},
      {"landmarks label",
       {{"--out", "landmarks label --recording rec --anchors a.csv --landmarks l.json --out {OUT}"},
        {"--yolo", "landmarks label --recording rec --anchors a.csv --landmarks l.json --out n.csv --yolo {OUT}"},
        {"--coco", "landmarks label --recording rec --anchors a.csv --landmarks l.json --out n.csv --coco {OUT}"}}},
      {"landmarks train", {{"--out", "landmarks train --recording rec --labels l.csv --out {OUT}"}}},
      {"landmarks detect",
       {{"--out", "landmarks detect --recording rec --detector model --out {OUT}"},
        {"--sheet", "landmarks detect --recording rec --detector model --out n.csv --sheet {OUT}"}}},
      {"landmarks views", {{"--out", "landmarks views --recording rec --detector model --out {OUT}"}}},
      {"landmarks check",
       {{"--out", "landmarks check --recording rec --anchors a.csv --landmarks l.json --out {OUT}"}}},
      {"poses colmap", {{"--out", "poses colmap --recording rec --out {OUT}"}}},
      {"import", {{"--out", "import --images imgs --fps 5 --camera panorama:60 --out {OUT}"}}},
      {"export", {{"--out", "export --tum --recording rec --out {OUT}"}}},
      {"zones learn", {{"--out", "zones learn --recording rec --out {OUT}"}}},
      {"zones eval",
       {{"--out", "zones eval --recording rec --model model --out {OUT}"},
        {"--matrix", "zones eval --recording rec --model model --out n.csv --matrix {OUT}"}}},
  };
  return table;
}

std::string With(std::string command, const std::string& out) {
  command.replace(command.find("{OUT}"), 5, out);
  return command;
}

class CliOutputsTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    for (const char* d : {"rec", "model", "imgs"}) fs::create_directories(root_ / d);
    WriteText(root_ / "rec" / "recording.json", "precious");
    for (const char* f : {"e.csv", "a.csv", "l.json", "l.csv", "in.csv"}) WriteText(root_ / f, "x\n1\n");
  }
  testing::CliResult Run(const std::string& args) { return RunSlowmark("-q " + args, root_, root_); }
};

TEST_F(CliOutputsTest, TheTableNamesEveryVerbsOutputs) {
  const auto r = RunSlowmark("--list-outputs", root_, root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  int verbs = 0;
  for (std::string line; std::getline(in, line);) {
    const size_t colon = line.find(':');
    ASSERT_NE(colon, std::string::npos) << line;
    const std::string verb = line.substr(0, colon);
    ASSERT_TRUE(Table().count(verb)) << "verb '" << verb << "' writes outputs the table does not walk";
    std::istringstream flags(line.substr(colon + 1));
    std::set<std::string> listed;
    for (std::string flag; flags >> flag;) {
      listed.insert(flag);
      EXPECT_TRUE(Table().at(verb).count(flag)) << verb << " " << flag << " is not in the table";
    }
    for (const auto& [flag, command] : Table().at(verb))
      EXPECT_TRUE(listed.count(flag)) << verb << " " << flag << " is in the table but not an output";
    ++verbs;
  }
  EXPECT_EQ(verbs, int(Table().size()));
}

TEST_F(CliOutputsTest, AnExistingOutputIsRefusedAndLeftAsItWas) {
  for (const auto& [verb, flags] : Table())
    for (const auto& [flag, command] : flags) {
      SCOPED_TRACE(verb + " " + flag);
      WriteText(root_ / "old_file", "precious");
      fs::create_directories(root_ / "old_folder");
      WriteText(root_ / "old_folder" / "inside", "precious");
      for (const char* existing : {"old_file", "old_folder"}) {
        const auto r = Run(With(command, existing));
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_NE(r.err.find(verb + ": " + flag + " " + existing + ": the "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("exists; nothing was written (--force replaces it"), std::string::npos) << r.err;
      }
      EXPECT_EQ(ReadText(root_ / "old_file"), "precious");
      EXPECT_EQ(ReadText(root_ / "old_folder" / "inside"), "precious");
      EXPECT_FALSE(fs::exists(root_ / "new.json") || fs::exists(root_ / "n.csv"));
    }
}

TEST_F(CliOutputsTest, AnOutputOnAnInputIsRefusedEvenWithForce) {
  int walked = 0;
  for (const auto& [verb, flags] : Table())
    for (const auto& [flag, command] : flags) {
      if (command.find("--recording rec ") == std::string::npos) continue;
      SCOPED_TRACE(verb + " " + flag);
      for (const char* same : {"rec", "./rec/../rec/"}) {
        const auto r = Run(With(command, same) + " --force");
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_NE(r.err.find(" is the input --recording rec: writing it would destroy the input"), std::string::npos)
            << r.err;
      }
      EXPECT_EQ(ReadText(root_ / "rec" / "recording.json"), "precious");
      ++walked;
    }
  EXPECT_EQ(walked, 22);  // every row that reads --recording
  // landmarks views --out REC, the case that deleted a recording.
  const auto views = Run("landmarks views --recording rec --detector model --out rec --force");
  EXPECT_NE(views.err.find("landmarks views: --out rec is the input --recording rec"), std::string::npos) << views.err;
  const auto holds = Run("landmarks views --recording rec/ --detector model/ --out . --force");
  EXPECT_NE(holds.err.find("holds the input"), std::string::npos) << holds.err;
}

TEST_F(CliOutputsTest, TwoOutputsOnOnePathAreRefused) {
  const auto label = Run("landmarks label --recording rec --anchors a.csv --landmarks l.json --coco F --out F --force");
  EXPECT_EQ(label.exit_code, 2);
  EXPECT_NE(label.err.find("are the same path"), std::string::npos) << label.err;
  const auto eval = Run("evaluate --recording rec --estimates e.csv --scaling F --out F --force");
  EXPECT_NE(eval.err.find("--out F and --scaling F are the same path"), std::string::npos) << eval.err;
  // metrics.md is written beside --out: --scaling there would be overwritten.
  const auto md = Run("evaluate --recording rec --estimates e.csv --out m.json --scaling m.md --force");
  EXPECT_NE(md.err.find("are the same path"), std::string::npos) << md.err;
  const auto inside = Run("landmarks label --recording rec --anchors a.csv --landmarks l.json --yolo y --out y/l.csv");
  EXPECT_NE(inside.err.find("lie one inside the other"), std::string::npos) << inside.err;
  EXPECT_FALSE(fs::exists(root_ / "F") || fs::exists(root_ / "y"));
}

TEST_F(CliOutputsTest, DefineWithoutAppendOnAnExistingFileIsRefused) {
  WriteText(root_ / "landmarks.json", "precious");
  const auto r = Run("landmarks define --recording rec --anchors a.csv --anchor 0 --auto --out landmarks.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exists; nothing was written (--force replaces it, --append adds to it)"), std::string::npos)
      << r.err;
  EXPECT_EQ(ReadText(root_ / "landmarks.json"), "precious");
  // With --append the file is read (here it is no landmarks.json: the reader says so).
  const auto append = Run("landmarks define --recording rec --anchors a.csv --anchor 0 --auto --append --out landmarks.json");
  EXPECT_EQ(append.err.find("exists; nothing was written"), std::string::npos) << append.err;
  EXPECT_EQ(ReadText(root_ / "landmarks.json"), "precious");
}

}  // namespace
}  // namespace slowmark
