// truth.csv (core/truth.h): the simulator's boxes of tags and landmarks per frame, read alone
// and with the recording, with errors naming the file, line and field.
#include "core/truth.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/recording.h"
#include "tests/core/sample_recording.h"

namespace slowmark {
namespace {

using testing::ExpectErrorAt;
using testing::Line;
using testing::ReplaceLine;
using testing::WriteSampleRecording;
using testing::WriteText;

class TruthTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    dir_ = root_ / "rec";
    WriteSampleRecording(dir_);
  }
  std::filesystem::path dir_;
};

TEST_F(TruthTest, RoundTrip) {
  const std::vector<TruthRow> rows = ReadTruth(dir_ / "truth.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[1].frame, 11);
  EXPECT_EQ(rows[1].kind, "tag");
  EXPECT_EQ(rows[1].id, 3);
  EXPECT_NEAR(rows[1].box.x, 60, 1e-9);
  EXPECT_NEAR(rows[1].box.h, 5.5, 1e-9);
  EXPECT_FALSE(rows[1].visible);
  EXPECT_TRUE(rows[2].visible);
  EXPECT_EQ(Line(dir_ / "truth.csv", 1), "frame,kind,id,x,y,w,h,visible");
  EXPECT_EQ(Line(dir_ / "truth.csv", 2), "10,tag,3,60.00,2.00,8.00,5.50,1");
}

TEST_F(TruthTest, BadKind) {
  ReplaceLine(dir_ / "truth.csv", 3, "11,tree,3,60.00,2.00,8.00,5.50,0");
  ExpectErrorAt([&] { ReadRecording(dir_); }, (dir_ / "truth.csv").string(), 3, "kind",
                "must be 'tag' or 'landmark'");
}

TEST_F(TruthTest, NegativeSize) {
  ReplaceLine(dir_ / "truth.csv", 4, "12,tag,3,60.00,2.00,-8.00,5.50,0");
  ExpectErrorAt([&] { ReadTruth(dir_ / "truth.csv"); }, (dir_ / "truth.csv").string(), 4, "w",
                ">= 0");
}

TEST_F(TruthTest, BoxOutOfRange) {
  ReplaceLine(dir_ / "truth.csv", 4, "12,tag,3,1e308,2.00,8.00,5.50,0");
  ExpectErrorAt([&] { ReadRecording(dir_); }, (dir_ / "truth.csv").string(), 4, "x", "out of range ('1e308'");
}

TEST_F(TruthTest, VisibleNotBinary) {
  ReplaceLine(dir_ / "truth.csv", 4, "12,tag,3,60.00,2.00,8.00,5.50,2");
  ExpectErrorAt([&] { ReadTruth(dir_ / "truth.csv"); }, (dir_ / "truth.csv").string(), 4,
                "visible", "0 or 1");
}

TEST_F(TruthTest, DuplicateRow) {
  ReplaceLine(dir_ / "truth.csv", 3, "10,tag,3,60.00,2.00,8.00,5.50,0");
  ExpectErrorAt([&] { ReadTruth(dir_ / "truth.csv"); }, (dir_ / "truth.csv").string(), 3, "id",
                "duplicate");
}

TEST_F(TruthTest, UnknownFrame) {
  ReplaceLine(dir_ / "truth.csv", 6, "99,tag,3,60.00,2.00,8.00,5.50,0");
  ExpectErrorAt([&] { ReadRecording(dir_); }, (dir_ / "truth.csv").string(), 6, "frame",
                "not in frames.csv");
}

TEST_F(TruthTest, MissingColumn) {
  WriteText(dir_ / "truth.csv", "frame,kind,id,x,y,w,h\n10,tag,3,1,2,3,4\n");
  ExpectErrorAt([&] { ReadTruth(dir_ / "truth.csv"); }, (dir_ / "truth.csv").string(), 1,
                "visible", "missing column");
}

}  // namespace
}  // namespace slowmark
