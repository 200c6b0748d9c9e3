#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
class AtomicFileTest : public testing::TempDirTest {};

TEST(PathWithin, FolderItselfOrInside) {
  EXPECT_TRUE(PathWithin("/a/b", "/a/b"));
  EXPECT_TRUE(PathWithin("/a/b/", "/a/b"));
  EXPECT_TRUE(PathWithin("/a/b/c", "/a/b/"));
  EXPECT_TRUE(PathWithin("/a/b/./c/../d", "/a/b/."));
  EXPECT_FALSE(PathWithin("/a/bc", "/a/b"));
  EXPECT_FALSE(PathWithin("/a", "/a/b"));
  EXPECT_TRUE(PathWithin("/x", "/"));
}

TEST_F(AtomicFileTest, WritesCreatesParentsAndReplaces) {
  const fs::path file = root_ / "a" / "b" / "c.txt";
  WriteFileAtomic(file, "first");
  EXPECT_EQ(ReadFile(file), "first");
  WriteFileAtomic(file, std::string("sec\0ond", 7));
  EXPECT_EQ(ReadFile(file), std::string("sec\0ond", 7));
  EXPECT_EQ(Entries(), std::vector<std::string>{"a"});
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root_ / "a" / "b")) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"c.txt"});  // no temporary left behind
}

TEST_F(AtomicFileTest, ReadFileNamesMissingFile) {
  try {
    ReadFile(root_ / "nope.csv");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.csv"), std::string::npos);
  }
  EXPECT_THROW(ReadFile(root_), Error);  // a folder
}

TEST_F(AtomicFileTest, WriteIntoUnwritablePlaceThrows) {
  WriteFileAtomic(root_ / "plain", "x");
  EXPECT_THROW(WriteFileAtomic(root_ / "plain" / "below.txt", "y"), Error);  // parent is a file
}

TEST_F(AtomicFileTest, ImageRoundTrip) {
  cv::Mat image(8, 12, CV_8UC3, cv::Scalar(10, 20, 30));
  WriteImageAtomic(root_ / "i.png", image);
  const cv::Mat back = cv::imread((root_ / "i.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0);
  EXPECT_THROW(WriteImageAtomic(root_ / "i.unknownext", image), Error);
}

TEST_F(AtomicFileTest, DirectoryAppearsOnlyOnCommit) {
  {
    AtomicDirectory dir(root_ / "out", false);
    WriteFileAtomic(dir.path() / "x.txt", "x");
    EXPECT_FALSE(fs::exists(root_ / "out"));
    dir.Commit();
  }
  EXPECT_EQ(ReadFile(root_ / "out" / "x.txt"), "x");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out"});
}

TEST_F(AtomicFileTest, DirectoryWithoutCommitLeavesNothing) {
  {
    AtomicDirectory dir(root_ / "out", false);
    WriteFileAtomic(dir.path() / "x.txt", "x");
  }
  EXPECT_TRUE(Entries().empty());
}

TEST_F(AtomicFileTest, DirectoryRefusesOrReplacesExisting) {
  fs::create_directories(root_ / "out");
  WriteFileAtomic(root_ / "out" / "old.txt", "old");
  EXPECT_THROW(AtomicDirectory(root_ / "out", false), Error);
  {
    AtomicDirectory dir(root_ / "out", true);
    WriteFileAtomic(dir.path() / "new.txt", "new");
    dir.Commit();
  }
  EXPECT_FALSE(fs::exists(root_ / "out" / "old.txt"));
  EXPECT_TRUE(fs::exists(root_ / "out" / "new.txt"));
  EXPECT_EQ(Entries(), std::vector<std::string>{"out"});
}

TEST_F(AtomicFileTest, DirectoryTargetWithTrailingSlash) {
  {
    AtomicDirectory dir((root_ / "out").string() + "/", false);
    EXPECT_EQ(dir.path().parent_path(), root_);
    WriteFileAtomic(dir.path() / "x.txt", "x");
    dir.Commit();
  }
  EXPECT_EQ(ReadFile(root_ / "out" / "x.txt"), "x");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out"});
}

}  // namespace
}  // namespace slowmark

namespace slowmark {
namespace {

namespace fs = std::filesystem;
class WriteTransactionTest : public testing::TempDirTest {};

TEST_F(WriteTransactionTest, NothingMovesInBeforeCommitThenAllTogether) {
  WriteFileAtomic(root_ / "old.csv", "old");
  {
    WriteTransaction tx;
    WriteFileAtomic(root_ / "old.csv", "new");
    WriteFileAtomic(root_ / "report" / "a.png", "png");
    AtomicDirectory dir(root_ / "model", false);
    WriteFileAtomic(dir.path() / "model.json", "{}");  // inside a folder being built: direct
    EXPECT_EQ(ReadFile(dir.path() / "model.json"), "{}");
    dir.Commit();
    EXPECT_EQ(ReadFile(root_ / "old.csv"), "old");
    EXPECT_FALSE(fs::exists(root_ / "report" / "a.png"));
    EXPECT_FALSE(fs::exists(root_ / "model"));
    WriteFileAtomic(root_ / "model" / "late.txt", "late");  // into an output already staged
    tx.Commit();
  }
  EXPECT_EQ(ReadFile(root_ / "old.csv"), "new");
  EXPECT_EQ(ReadFile(root_ / "report" / "a.png"), "png");
  EXPECT_EQ(ReadFile(root_ / "model" / "model.json"), "{}");
  EXPECT_EQ(ReadFile(root_ / "model" / "late.txt"), "late");
  std::vector<std::string> names = Entries();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"model", "old.csv", "report"}));  // no temporaries
}

TEST_F(WriteTransactionTest, AFailedCommandLeavesTheOldOutputsAndNoNewOnes) {
  WriteFileAtomic(root_ / "labels.csv", "old");
  {
    WriteTransaction tx;
    WriteFileAtomic(root_ / "labels.csv", "new");
    WriteFileAtomic(root_ / "deep" / "er" / "coco.json", "new");
    AtomicDirectory dir(root_ / "yolo", true);
    WriteFileAtomic(dir.path() / "a.txt", "x");
    dir.Commit();
  }  // destroyed without Commit: the command failed
  EXPECT_EQ(ReadFile(root_ / "labels.csv"), "old");
  EXPECT_EQ(Entries(), std::vector<std::string>{"labels.csv"});  // the folders it made are gone too
}

TEST_F(WriteTransactionTest, AnExistingFolderIsReplacedWhole) {
  WriteFileAtomic(root_ / "views" / "stale.bin", "stale");
  {
    WriteTransaction tx;
    AtomicDirectory dir(root_ / "views", true);
    WriteFileAtomic(dir.path() / "fresh.bin", "fresh");
    dir.Commit();
    tx.Commit();
  }
  EXPECT_FALSE(fs::exists(root_ / "views" / "stale.bin"));
  EXPECT_EQ(ReadFile(root_ / "views" / "fresh.bin"), "fresh");
  EXPECT_EQ(Entries(), std::vector<std::string>{"views"});
}

TEST_F(WriteTransactionTest, AnOutputWrittenMeanwhileByAnotherRunIsRefused) {
  WriteTransaction tx;
  WriteFileAtomic(root_ / "a.csv", "mine");
  WriteFileAtomic(root_ / "b.csv", "mine");
  testing::WriteText(root_ / "b.csv", "theirs");  // a concurrent run committed b.csv first
  try {
    tx.Commit({root_ / "a.csv", root_ / "b.csv"});
    ADD_FAILURE() << "expected a refusal";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.csv: another run wrote it"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root_ / "a.csv"));  // none of this run's outputs
  EXPECT_EQ(ReadFile(root_ / "b.csv"), "theirs");
}

TEST_F(WriteTransactionTest, OnlyOneAtATime) {
  WriteTransaction tx;
  EXPECT_EQ(WriteTransaction::Current(), &tx);
  EXPECT_THROW(WriteTransaction second, InternalError);
}

}  // namespace
}  // namespace slowmark
