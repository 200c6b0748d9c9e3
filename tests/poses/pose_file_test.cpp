// SE(2) interpolation of timed poses (poses/pose_file.h).
#include "poses/pose_file.h"

#include <gtest/gtest.h>

#include <cmath>

namespace slowmark {
namespace {

TEST(Interpolation, ExactAtSamplesAndOnAnArc) {
  // A robot on a circle of radius 2 about the origin, counter-clockwise, heading tangent.
  const double r = 2.0;
  const auto on_circle = [r](double angle) {
    return Pose2{r * std::cos(angle), r * std::sin(angle), angle + 0.5 * kPi};
  };
  const std::vector<TimedPose2> samples = {{1.0, on_circle(0.0)}, {3.0, on_circle(1.2)},
                                           {4.0, on_circle(1.3)}};
  for (const TimedPose2& s : samples) {
    const std::optional<Pose2> p = InterpolatePose2(samples, s.t);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->x, s.pose.x);
    EXPECT_EQ(p->y, s.pose.y);
    EXPECT_EQ(p->yaw, s.pose.yaw);
  }
  const std::optional<Pose2> mid = InterpolatePose2(samples, 2.0);  // halfway along the arc
  ASSERT_TRUE(mid);
  const Pose2 expected = on_circle(0.6);
  EXPECT_NEAR(mid->x, expected.x, 1e-12);
  EXPECT_NEAR(mid->y, expected.y, 1e-12);
  EXPECT_NEAR(mid->yaw, expected.yaw, 1e-12);
  EXPECT_FALSE(InterpolatePose2(samples, 0.999));
  EXPECT_FALSE(InterpolatePose2(samples, 4.001));
  EXPECT_FALSE(InterpolatePose2({}, 1.0));
}

TEST(Interpolation, YawTakesTheShortestArcAndStraightLinesStayStraight) {
  const std::vector<TimedPose2> turn = {{0, {0, 0, 3.0}}, {1, {0, 0, -3.0}}};
  const std::optional<Pose2> p = InterpolatePose2(turn, 0.5);
  ASSERT_TRUE(p);
  EXPECT_NEAR(WrapAngle(p->yaw - kPi), 0.0, 1e-12);  // through pi, not through 0
  const std::vector<TimedPose2> line = {{0, {1, 1, 0.5}}, {2, {3, 2, 0.5}}};
  const std::optional<Pose2> q = InterpolatePose2(line, 0.5);
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->x, 1.5, 1e-12);
  EXPECT_NEAR(q->y, 1.25, 1e-12);
  EXPECT_EQ(q->yaw, 0.5);
}

}  // namespace
}  // namespace slowmark
