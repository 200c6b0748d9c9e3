#include "poses/tag_scale.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark {
namespace {

TEST(TagScale, RaysThroughOnePointMeetThere) {
  const Eigen::Vector3d point(1.5, -2, 0.7);
  std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {3, 0, 0.5}, {0, -4, 1}, {2, 2, 0}};
  std::vector<Eigen::Vector3d> directions;
  for (const auto& c : centres) directions.push_back(2.5 * (point - c));  // any length
  EXPECT_LT((NearestPointToRays(centres, directions) - point).norm(), 1e-12);
}

TEST(TagScale, NoisyRaysGiveTheLeastSquaresPoint) {
  // Two skew rays: the nearest point is the midpoint of their common perpendicular.
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {0, 0, 1}};
  const std::vector<Eigen::Vector3d> directions = {{1, 0, 0}, {0, 1, 0}};
  EXPECT_LT((NearestPointToRays(centres, directions) - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-12);
}

TEST(TagScale, ParallelRaysAreAnError) {
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3d> directions = {{1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW(NearestPointToRays(centres, directions), Error);
  EXPECT_THROW(NearestPointToRays({centres[0]}, {directions[0]}), Error);
}

TEST(TagScale, OptionsNeedATagSize) {
  TagScaleOptions options;
  EXPECT_THROW(options.Check(), UsageError);
  options.tag_size = 0.2376;
  EXPECT_NO_THROW(options.Check());
}

}  // namespace
}  // namespace slowmark
