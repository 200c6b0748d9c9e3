#include "landmarks/detection_sheet.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

class DetectionSheetTest : public testing::TempDirTest {};

bool IsColour(const cv::Vec3b& p, const cv::Vec3b& c) {
  return std::abs(p[0] - c[0]) < 3 && std::abs(p[1] - c[1]) < 3 && std::abs(p[2] - c[2]) < 3;
}

TEST_F(DetectionSheetTest, DrawsDetectionsAcrossTheSeamAndTruthInWhite) {
  testing::SyntheticScene scene;
  scene.frames = 3;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "rec", scene, false);
  // Frame 10 (the first): a detection of landmark 0 that crosses the seam, a truth box elsewhere.
  const std::vector<DetectionRow> det = {{10, 0, Box{470, 30, 30, 40}, 1.5}};
  const std::vector<TruthRow> truth = {{10, "landmark", 0, Box{200, 20, 40, 40}, true},
                                       {10, "landmark", 1, Box{300, 20, 40, 40}, false}};
  DetectionSheetOptions o;
  o.frames = 3;
  const cv::Mat sheet = DetectionSheet(rec, det, truth, o);
  ASSERT_EQ(sheet.cols, scene.width);
  ASSERT_EQ(sheet.rows, 3 * scene.height);
  const cv::Vec3b red(40, 40, 230), white(255, 255, 255);
  EXPECT_TRUE(IsColour(sheet.at<cv::Vec3b>(50, 470), red));  // left edge, right of the seam
  EXPECT_TRUE(IsColour(sheet.at<cv::Vec3b>(50, 19), red));   // right edge, wrapped: 470 + 30 - 480 - 1
  EXPECT_TRUE(IsColour(sheet.at<cv::Vec3b>(40, 200), white));
  EXPECT_FALSE(IsColour(sheet.at<cv::Vec3b>(40, 300), white));  // not visible: not drawn
  // The other frames have no detections drawn at that place.
  EXPECT_FALSE(IsColour(sheet.at<cv::Vec3b>(scene.height + 50, 470), red));
}

TEST_F(DetectionSheetTest, BadOptionsAreRejected) {
  DetectionSheetOptions o;
  o.frames = 0;
  EXPECT_THROW(o.Check(), UsageError);
}

}  // namespace
}  // namespace slowmark
