#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
class AtomicFileTest : public testing::TempDirTest {};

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
