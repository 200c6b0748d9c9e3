// anchors.csv: exact round trips and one located error per kind of bad input.
#include "anchors/anchors_csv.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

using testing::TempDirTest;
using testing::WriteText;

class AnchorsCsvTest : public TempDirTest {
 protected:
  std::string ErrorOf(const std::string& text) {
    WriteText(root_ / "anchors.csv", text);
    try {
      ReadAnchors(root_ / "anchors.csv");
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(AnchorsCsvTest, RoundTripSortsByFrameAndId) {
  std::vector<AnchorRow> rows = {{3, 1, {1439.5, 20.25, 12, 14}, AnchorSource::kTracker, 0.75},
                                 {3, 0, {10, 20, 30, 40}, AnchorSource::kDetector, 87.125},
                                 {1, 2, {5, 6, 7, 8}, AnchorSource::kDetector, 50}};
  rows[1].corners = std::array<Eigen::Vector2d, 4>{{{10, 20}, {40, 21.5}, {39.75, 60}, {10.25, 59}}};
  WriteAnchors(root_ / "a.csv", rows);
  const std::string text = testing::ReadText(root_ / "a.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,id,x,y,w,h,source,score,corners");
  const std::vector<AnchorRow> back = ReadAnchors(root_ / "a.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].frame, 1);
  EXPECT_EQ(back[1].id, 0);
  EXPECT_EQ(back[2].source, AnchorSource::kTracker);
  EXPECT_DOUBLE_EQ(back[2].box.x, 1439.5);
  EXPECT_DOUBLE_EQ(back[2].box.y, 20.25);
  EXPECT_DOUBLE_EQ(back[1].score, 87.125);
  ASSERT_TRUE(back[1].corners.has_value());
  EXPECT_DOUBLE_EQ((*back[1].corners)[2].x(), 39.75);
  EXPECT_DOUBLE_EQ((*back[1].corners)[1].y(), 21.5);
  EXPECT_FALSE(back[0].corners.has_value());
  EXPECT_FALSE(back[2].corners.has_value());
}

TEST_F(AnchorsCsvTest, ReadsFilesWithoutTheCornersColumn) {
  std::ofstream(root_ / "anchors.csv") << "frame,id,x,y,w,h,source,score\n0,1,1,2,3,4,detector,1\n";
  const std::vector<AnchorRow> rows = ReadAnchors(root_ / "anchors.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].corners.has_value());
}

TEST_F(AnchorsCsvTest, NamesFileLineAndField) {
  const std::string header = "frame,id,x,y,w,h,source,score\n";
  EXPECT_NE(ErrorOf(header + "0,1,1,2,3,4,yolo,1\n").find("anchors.csv:2: field 'source'"), std::string::npos);
  EXPECT_NE(ErrorOf(header + "0,1,1,2,0,4,detector,1\n").find("anchors.csv:2: field 'w'"), std::string::npos);
  EXPECT_NE(ErrorOf(header + "0,1,1,2,3,4,detector,1\n0,1,1,2,3,4,tracker,1\n").find("anchors.csv:3: field 'id': duplicate"),
            std::string::npos);
  EXPECT_NE(ErrorOf(header + "4,1,1,2,3,4,detector,1\n2,1,1,2,3,4,detector,1\n").find("anchors.csv:3: field 'frame'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("frame,id,x,y,w,h,score\n").find("anchors.csv:1: field 'source'"), std::string::npos);
  EXPECT_NE(ErrorOf(header + "0,1,abc,2,3,4,detector,1\n").find("anchors.csv:2: field 'x'"), std::string::npos);
  const std::string with_corners = "frame,id,x,y,w,h,source,score,corners\n";
  EXPECT_NE(ErrorOf(with_corners + "0,1,1,2,3,4,detector,1,1 2 3\n").find("anchors.csv:2: field 'corners': must be 8"),
            std::string::npos);
  EXPECT_NE(ErrorOf(with_corners + "0,1,1,2,3,4,detector,1,1 2 3 4 5 6 7 8 9\n").find("field 'corners'"), std::string::npos);
  EXPECT_NE(ErrorOf("frame,id,x,y,w,h,source,score,colour\n").find("anchors.csv:1: field 'colour': unknown column"),
            std::string::npos);
}

}  // namespace
}  // namespace slowmark
