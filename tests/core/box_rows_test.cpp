#include "core/box_rows.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class BoxRows : public testing::TempDirTest {
 protected:
  const std::vector<std::string> columns_ = {"frame", "id", "x", "y", "w", "h", "score", "note"};
  // The error of reading `text` as a box-row table with `required` columns, or "no error".
  std::string ErrorOf(const std::string& text, size_t required = 7) {
    testing::WriteText(root_ / "t.csv", text);
    try {
      const CsvReader csv(root_ / "t.csv", [&](const CsvReader& c) { CheckBoxRowHeader(c, columns_, required); });
      for (size_t row = 0; row < csv.rows(); ++row) {
        const BoxRow r = ParseBoxRow(csv, row);
        if (row > 0) CheckBoxRowOrder(csv, row, ParseBoxRow(csv, row - 1), r, "thing");
      }
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(BoxRows, ReadsAndWritesTheSixColumns) {
  testing::WriteText(root_ / "t.csv", "frame,id,x,y,w,h,score\n4,2,1.5,2,3,4.25,0.5\n");
  const CsvReader csv(root_ / "t.csv");
  const BoxRow r = ParseBoxRow(csv, 0);
  EXPECT_EQ(r.frame, 4);
  EXPECT_EQ(r.id, 2);
  EXPECT_EQ(r.box.x, 1.5);
  EXPECT_EQ(r.box.h, 4.25);
  EXPECT_EQ(BoxRowFields(r.frame, r.id, r.box), (std::vector<std::string>{"4", "2", "1.50", "2.00", "3.00", "4.25"}));
  EXPECT_TRUE(BoxRowBefore(1, 9, 2, 0));
  EXPECT_TRUE(BoxRowBefore(2, 0, 2, 1));
  EXPECT_FALSE(BoxRowBefore(2, 1, 2, 1));
}

TEST_F(BoxRows, HeaderErrorsNameTheColumn) {
  EXPECT_EQ(ErrorOf("frame,id,x,y,w,h,score\n"), "no error");
  EXPECT_EQ(ErrorOf("frame,id,x,y,w,h,score,note\n"), "no error");
  EXPECT_NE(ErrorOf("frame,id,x,y,w,score\n").find("t.csv:1: field 'h': missing column (the header is "
                                                    "frame,id,x,y,w,h,score[,note])"),
            std::string::npos);
  EXPECT_NE(ErrorOf("frame,id,x,y,w,h,score,colour\n").find("field 'colour': unknown column"), std::string::npos);
  EXPECT_NE(ErrorOf("frame,id,x,y,w,h,score,note,more\n").find("field 'more': extra column"), std::string::npos);
  EXPECT_NE(ErrorOf("frame,id,x,y,w,h,score,note,more\n", 8).find("field 'more': unknown or extra column"),
            std::string::npos);
}

TEST_F(BoxRows, RowErrorsNameLineAndField) {
  const std::string head = "frame,id,x,y,w,h,score\n";
  EXPECT_NE(ErrorOf(head + "-1,0,1,1,1,1,0\n").find("t.csv:2: field 'frame': must be >= 0"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "0,1000001,1,1,1,1,0\n").find("field 'id': must be in 0..1000000"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "0,1,1,1,0,1,0\n").find("field 'w': must be > 0 px"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "0,1,1,1,1,-2,0\n").find("field 'h': must be > 0 px"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "3,1,1,1,1,1,0\n3,1,1,1,1,1,0\n").find("t.csv:3: field 'id': duplicate thing 1 in frame 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "3,1,1,1,1,1,0\n2,1,1,1,1,1,0\n").find("t.csv:3: field 'frame': rows must be in increasing "
                                                                  "(frame, id) order"),
            std::string::npos);
}

}  // namespace
}  // namespace slowmark
