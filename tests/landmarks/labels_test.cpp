// Labels (landmarks/labels.h): generated from the anchors, labels.csv written and read with
// errors naming the file, line and field, and the YOLO and COCO exports.
#include "landmarks/labels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "landmarks/define.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

using testing::SyntheticScene;

using LabelsTest = testing::AnchoredSceneTest;

TEST_F(LabelsTest, LabelsCsvRoundTripAndErrors) {
  const auto labels = GenerateLabels(rec_, anchors_, AppendSpecs({}, {DefineFromOffset(Context(), "left", 1)}));
  WriteLabels(root_ / "labels.csv", labels);
  const auto back = ReadLabels(root_ / "labels.csv");
  ASSERT_EQ(back.size(), labels.size());
  EXPECT_NEAR(back[3].box.x, labels[3].box.x, 0.005);
  testing::WriteText(root_ / "bad.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,3,4,manual\n");
  EXPECT_NE(testing::ErrorMessageOf([&] { ReadLabels(root_ / "bad.csv"); }).find("bad.csv:2: field 'source'"), std::string::npos);
  testing::WriteText(root_ / "absent.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,3,4,detector\n999,0,1,2,3,4,detector\n");
  const auto absent = ReadLabels(root_ / "absent.csv");
  EXPECT_NE(testing::ErrorMessageOf([&] { CheckLabelFrames(absent, root_ / "absent.csv", rec_); }).find("absent.csv:3: field 'frame'"),
            std::string::npos);
}

// Issue 24: labels whose boxes no image can hold are refused.
TEST_F(LabelsTest, BoxesOutsideTheirRangeAreRefused) {
  testing::WriteText(root_ / "wide.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,1e308,4,detector\n");
  EXPECT_NE(testing::ErrorMessageOf([&] { ReadLabels(root_ / "wide.csv"); }).find("wide.csv:2: field 'w': out of range"),
            std::string::npos);
  testing::WriteText(root_ / "far.csv", "frame,landmark,x,y,w,h,source\n10,0,-2e6,2,3,4,detector\n");
  EXPECT_NE(testing::ErrorMessageOf([&] { ReadLabels(root_ / "far.csv"); }).find("far.csv:2: field 'x': out of range"),
            std::string::npos);
}

TEST_F(LabelsTest, YoloAndCocoSplitSeamBoxes) {
  std::vector<LandmarkSpec> specs(1);
  specs[0].name = "target";
  const std::vector<LabelRow> labels = {{10, 0, {470, 20, 20, 10}, AnchorSource::kDetector},
                                        {11, 0, {100, 20, 20, 10}, AnchorSource::kTracker}};
  ExportYolo(rec_, labels, specs, root_ / "yolo");
  EXPECT_EQ(testing::ReadText(root_ / "yolo" / "classes.txt"), "target\n");
  const std::string first = testing::ReadText(root_ / "yolo" / "labels" / "000010.txt");
  EXPECT_EQ(std::count(first.begin(), first.end(), '\n'), 2) << first;
  EXPECT_EQ(testing::ReadText(root_ / "yolo" / "labels" / "000011.txt"), "0 0.229167 0.208333 0.041667 0.083333\n");
  ExportCoco(rec_, labels, specs, root_ / "coco.json");
  const auto j = nlohmann::json::parse(testing::ReadText(root_ / "coco.json"));
  EXPECT_EQ(j["images"].size(), 2u);
  EXPECT_EQ(j["annotations"].size(), 3u);
  EXPECT_EQ(j["annotations"][1]["bbox"][2], 10.0);
}

}  // namespace
}  // namespace slowmark
