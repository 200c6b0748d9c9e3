// The lawn of a recording (core/lawn.h): scene.json's polygon and obstacles, or the convex hull
// of the truth positions.
#include "core/lawn.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/sample_recording.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

TEST(Lawn, ConvexHullDropsInnerPoints) {
  const auto hull = ConvexHull({{0, 0}, {2, 0}, {1, 1}, {2, 2}, {0, 2}, {1, 0.5}, {2, 0}});
  EXPECT_EQ(hull.size(), 4u);
  Lawn lawn;
  lawn.polygon = hull;
  EXPECT_DOUBLE_EQ(lawn.PolygonArea(), 4.0);
  EXPECT_TRUE(lawn.Drivable({1, 1}));
  EXPECT_FALSE(lawn.Drivable({3, 1}));
}

TEST(Lawn, ObstaclesAreNotDrivable) {
  Lawn lawn;
  lawn.polygon = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  LawnObstacle bed;
  bed.center = {5, 5};
  bed.half = {2, 0.5};
  bed.yaw = M_PI / 2;  // rotated: 1 m wide along x, 4 m along y
  lawn.obstacles.push_back(bed);
  EXPECT_FALSE(lawn.Drivable({5, 6.8}));
  EXPECT_TRUE(lawn.Drivable({6.8, 5}));
}

class LawnFileTest : public testing::TempDirTest {};

TEST_F(LawnFileTest, ReadsSceneJsonAndNamesBadFields) {
  testing::WriteSampleRecording(root_ / "rec");
  const Recording rec = ReadRecording(root_ / "rec");
  // No scene.json: the convex hull of the truth positions; they lie on a line here (x 1..3,
  // y 2..1), so the box around them, 0.5 m wider.
  const Lawn box = ReadLawn(rec);
  EXPECT_NE(box.source.find("one line"), std::string::npos);
  EXPECT_NEAR(box.PolygonArea(), 3.0 * 2.0, 1e-9);
  testing::WriteText(rec.dir / "scene.json",
                     R"({"lawn": [[0,0],[4,0],[4,3],[0,3]], "obstacles": [{"center": [1,1], "radius": 0.5, "low": false}]})");
  const Lawn lawn = ReadLawn(rec);
  EXPECT_EQ(lawn.source, "scene.json");
  EXPECT_DOUBLE_EQ(lawn.PolygonArea(), 12.0);
  EXPECT_FALSE(lawn.Drivable({1.2, 1.1}));
  EXPECT_TRUE(lawn.Drivable({3, 2}));
  testing::WriteText(rec.dir / "scene.json", R"({"lawn": [[0,0],[4,0],[4,"x"]]})");
  try {
    ReadLawn(rec);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json: field 'lawn[2]'"), std::string::npos) << e.what();
  }
  testing::WriteText(rec.dir / "scene.json", R"({"lawn": [[0,0],[4,0],[4,3]], "obstacles": [{"center": [1,1]}]})");
  EXPECT_THROW(ReadLawn(rec), Error);
}

}  // namespace
}  // namespace slowmark
