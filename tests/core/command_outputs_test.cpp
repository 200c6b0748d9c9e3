// core/command_outputs: a command's outputs are checked before it starts (issue 24 §1).
#include "core/command_outputs.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::WriteText;

class CommandOutputsTest : public testing::TempDirTest {
 protected:
  // The UsageError's message, or "" when Check() passes.
  static std::string Refusal(const CommandOutputs& c) {
    try {
      c.Check();
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(CommandOutputsTest, OutputThatIsOrHoldsAnInputIsRefused) {
  fs::create_directories(root_ / "rec" / "images");
  CommandOutputs same("landmarks views", true);
  same.AddInput("--recording", root_ / "rec");
  same.AddOutput("--out", root_ / "rec" / ".");
  EXPECT_NE(Refusal(same).find("--out"), std::string::npos);
  EXPECT_NE(Refusal(same).find("is the input --recording"), std::string::npos) << Refusal(same);

  CommandOutputs holds("map", true);
  holds.AddInput("--recording", root_ / "rec" / "images");
  holds.AddOutput("--out", root_ / "rec");
  EXPECT_NE(Refusal(holds).find("holds the input --recording"), std::string::npos) << Refusal(holds);

  CommandOutputs inside("landmarks label", false);  // an output inside an input folder is fine
  inside.AddInput("--recording", root_ / "rec");
  inside.AddOutput("--out", root_ / "rec" / "labels.csv");
  EXPECT_EQ(Refusal(inside), "");
}

TEST_F(CommandOutputsTest, SymbolicLinksAreResolved) {
  fs::create_directories(root_ / "rec");
  fs::create_directory_symlink(root_ / "rec", root_ / "alias");
  CommandOutputs c("landmarks views", true);
  c.AddInput("--recording", root_ / "rec");
  c.AddOutput("--out", root_ / "alias");
  EXPECT_NE(Refusal(c), "");
}

TEST_F(CommandOutputsTest, TwoOutputsOnOnePathAreRefused) {
  CommandOutputs c("landmarks label", true);
  c.AddOutput("--out", root_ / "f.json");
  c.AddOutput("--coco", root_ / "sub" / ".." / "f.json");
  EXPECT_NE(Refusal(c).find("are the same path"), std::string::npos) << Refusal(c);
  CommandOutputs nested("landmarks label", true);
  nested.AddOutput("--yolo", root_ / "y");
  nested.AddOutput("--out", root_ / "y" / "labels.csv");
  EXPECT_NE(Refusal(nested).find("one inside the other"), std::string::npos) << Refusal(nested);
}

TEST_F(CommandOutputsTest, ExistingOutputNeedsForceForFilesAndFolders) {
  WriteText(root_ / "a.csv", "x");
  fs::create_directories(root_ / "model");
  for (const fs::path& p : {root_ / "a.csv", root_ / "model"}) {
    CommandOutputs refuse("anchors", false);
    refuse.AddOutput("--out", p);
    EXPECT_NE(Refusal(refuse).find("exists; nothing was written (--force replaces it)"), std::string::npos);
    EXPECT_TRUE(refuse.MustNotExist().empty());
    CommandOutputs force("anchors", true);
    force.AddOutput("--out", p);
    EXPECT_EQ(Refusal(force), "");
  }
  CommandOutputs updated("landmarks define", false);  // --append: read and extended
  updated.AddInput("--recording", root_ / "rec");
  updated.AddUpdated("--out", root_ / "a.csv");
  EXPECT_EQ(Refusal(updated), "");
  CommandOutputs fresh("anchors", false);
  fresh.AddOutput("--out", root_ / "new.csv");
  EXPECT_EQ(Refusal(fresh), "");
  ASSERT_EQ(fresh.MustNotExist().size(), 1u);
  EXPECT_EQ(fresh.MustNotExist()[0], root_ / "new.csv");
}

TEST_F(CommandOutputsTest, StaleTemporariesOfDeadRunsAreRemoved) {
  // pid 2^22 + 1 is above Linux's pid_max limit, so no process has it.
  WriteText(root_ / "a.csv.tmp-4194305-0", "half");
  fs::create_directories(root_ / "a.csv.tmp-4194305-1");
  WriteText(root_ / ("a.csv.tmp-" + std::to_string(getpid()) + "-7"), "mine, alive");
  WriteText(root_ / "a.csv.tmp-x-1", "not ours");
  CommandOutputs c("anchors", false);
  c.AddOutput("--out", root_ / "a.csv");
  EXPECT_EQ(Refusal(c), "");
  EXPECT_FALSE(fs::exists(root_ / "a.csv.tmp-4194305-0"));
  EXPECT_FALSE(fs::exists(root_ / "a.csv.tmp-4194305-1"));
  EXPECT_TRUE(fs::exists(root_ / ("a.csv.tmp-" + std::to_string(getpid()) + "-7")));
  EXPECT_TRUE(fs::exists(root_ / "a.csv.tmp-x-1"));
}

}  // namespace
}  // namespace slowmark
