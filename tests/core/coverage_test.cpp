// Coverage of the lawn by the mapping positions (issue 22, "where the map holds").
#include "core/coverage.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace slowmark {
namespace {

Lawn Square(double side) {
  Lawn lawn;
  lawn.polygon = {{0, 0}, {side, 0}, {side, side}, {0, side}};
  lawn.source = "test";
  return lawn;
}

std::vector<Eigen::Vector2d> Line(double y, double x0, double x1, int points) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < points; ++i) out.emplace_back(x0 + (x1 - x0) * i / (points - 1), y);
  return out;
}

// A straight path across a 10 m square covers the strip within 0.5 m of it: 10 of the 100 rows
// of 0.1 m cells whose centres lie within 0.5 m (4.55 .. 5.45), exactly.
TEST(Coverage, StraightPathOnASquareIsExact) {
  const CoverageReport r = ComputeCoverage(Square(10), Line(5.0, 0, 10, 2001));
  EXPECT_DOUBLE_EQ(r.share, 0.1);
  EXPECT_NEAR(r.lawn_m2, 100, 1e-9);
  EXPECT_NEAR(r.covered_m2, 10, 1e-9);
  EXPECT_TRUE(r.low());
  ASSERT_EQ(r.uncovered.size(), 2u);  // the strips north and south, 45 m^2 each
  EXPECT_NEAR(r.uncovered[0].area_m2, 45, 1e-9);
  EXPECT_NEAR(r.uncovered[1].area_m2, 45, 1e-9);
  std::set<std::string> where = {r.uncovered[0].where, r.uncovered[1].where};
  EXPECT_EQ(where, (std::set<std::string>{"north", "south"}));
  EXPECT_NE(r.BriefReport("the run").find("Drive the mapping run through"), std::string::npos);
}

TEST(Coverage, ObstaclesAreNotLawnAndDenseRunsCoverAll) {
  Lawn lawn = Square(4);
  LawnObstacle tree;
  tree.center = {2, 2};
  tree.radius = 1;
  lawn.obstacles.push_back(tree);
  std::vector<Eigen::Vector2d> path;
  for (double y = 0.25; y < 4; y += 0.5) {
    const auto row = Line(y, 0, 4, 401);
    path.insert(path.end(), row.begin(), row.end());
  }
  const CoverageReport r = ComputeCoverage(lawn, path);
  EXPECT_DOUBLE_EQ(r.share, 1.0);
  EXPECT_NEAR(r.lawn_m2, 16 - M_PI, 0.1);  // the tree's disc is not lawn
  EXPECT_FALSE(r.low());
  EXPECT_TRUE(r.uncovered.empty());
  EXPECT_EQ(r.BriefReport("the run").find("warning"), std::string::npos);
}

// The uncovered ring around a tree in the middle of the lawn has its centroid on the tree; the
// point the report names ("around ...") and draws lies in the ring, nearest that centroid.
TEST(Coverage, AnAreaIsNamedByAPointInIt) {
  Lawn lawn = Square(10);
  LawnObstacle tree;
  tree.center = {5, 5};
  tree.radius = 1.5;
  lawn.obstacles.push_back(tree);
  std::vector<Eigen::Vector2d> path;  // the border only: the ring between it and the tree is left out
  for (const auto& side : {Line(0.2, 0, 10, 1001), Line(9.8, 0, 10, 1001)}) path.insert(path.end(), side.begin(), side.end());
  for (double y = 0; y <= 10; y += 0.01) {
    path.emplace_back(0.2, y);
    path.emplace_back(9.8, y);
  }
  const CoverageReport r = ComputeCoverage(lawn, path);
  ASSERT_EQ(r.uncovered.size(), 1u);
  const UncoveredArea& a = r.uncovered[0];
  EXPECT_NEAR(a.centroid.x(), 5, 0.05);
  EXPECT_NEAR(a.centroid.y(), 5, 0.05);
  const double d = (a.inside - tree.center).norm();
  EXPECT_GT(d, 1.5);         // not on the tree
  EXPECT_LT(d, 1.5 + 0.15);  // the ring's cell nearest the tree's centre
  char around[64];
  std::snprintf(around, sizeof around, "around (%.1f, %.1f) m", a.inside.x(), a.inside.y());
  EXPECT_NE(r.BriefReport("the run").find(around), std::string::npos) << r.BriefReport("the run");
}

TEST(Coverage, WritesAPictureAndRejectsBadOptions) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "slowmark_coverage_test.png";
  const auto path = Line(5.0, 0, 10, 200);
  WriteCoveragePng(file, Square(10), path, ComputeCoverage(Square(10), path), "test");
  const cv::Mat img = cv::imread(file.string());
  EXPECT_GT(img.cols, 300);
  std::filesystem::remove(file);
  CoverageOptions o;
  o.radius_m = 0;
  EXPECT_THROW(o.Check(), Error);
  o = CoverageOptions();
  o.cell_m = 1.0;  // larger than the radius
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace slowmark
