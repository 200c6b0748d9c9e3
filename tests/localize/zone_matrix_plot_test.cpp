#include "localize/zone_matrix_plot.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class ZoneMatrixPlotTest : public testing::TempDirTest {};

TEST_F(ZoneMatrixPlotTest, OneRowPerTrueZoneOneColumnPerPrediction) {
  testing::WriteText(root_ / "m.csv", "truth,patio,orchard,no decision\npatio,18,0,2\norchard,1,14,5\nshed,0,0,3\n");
  const cv::Mat image = DrawZoneMatrix(root_ / "m.csv");
  EXPECT_EQ(image.type(), CV_8UC3);
  EXPECT_EQ(image.cols, 170 + 3 * 100 + 20);
  EXPECT_EQ(image.rows, 70 + 3 * 36 + 20);
  // The patio row's diagonal cell (18 of 20) is shaded green.
  const cv::Vec3b cell = image.at<cv::Vec3b>(70 + 3, 170 + 3);
  EXPECT_GT(cell[1], cell[2]);
  EXPECT_LT(cell[0], 200);
}

TEST_F(ZoneMatrixPlotTest, RefusesOtherFiles) {
  testing::WriteText(root_ / "m.csv", "frame,truth,predicted\n1,a,b\n");
  EXPECT_THROW(DrawZoneMatrix(root_ / "m.csv"), Error);
  testing::WriteText(root_ / "m.csv", "truth,a,no decision\na,-1,0\n");
  try {
    DrawZoneMatrix(root_ / "m.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.csv:2: field 'a': a count must be >= 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slowmark
