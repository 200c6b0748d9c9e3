#include "poses/odometry_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/error.h"

namespace slowmark {
namespace {

// A curving drive (truth), its reconstruction in an arbitrary planar frame (scale 0.3, turned
// by 1 rad, shifted), and odometry that drifts in heading by `yaw_drift` rad per metre.
struct Drive {
  std::vector<Pose2> truth, odometry;
  std::vector<Eigen::Vector2d> level_xy;
  std::vector<double> level_yaw;
};

Drive MakeDrive(double yaw_drift, double scale_error) {
  Drive d;
  Pose2 p{2, 3, 0.5}, o = p;
  const Eigen::Rotation2Dd model(1.0);
  for (int i = 0; i < 80; ++i) {
    d.truth.push_back(p);
    d.odometry.push_back(o);
    d.level_xy.push_back(0.3 * (model * Eigen::Vector2d(p.x, p.y)) + Eigen::Vector2d(-4, 7));
    d.level_yaw.push_back(WrapAngle(p.yaw + 1.0));
    const double step = 0.5, turn = 0.05 * std::sin(0.1 * i);
    p = {p.x + step * std::cos(p.yaw), p.y + step * std::sin(p.yaw), p.yaw + turn};
    const double o_step = step * (1 + scale_error);
    o = {o.x + o_step * std::cos(o.yaw), o.y + o_step * std::sin(o.yaw),
         o.yaw + turn + yaw_drift * step};
  }
  return d;
}

double MedianError(const Similarity2& t, const Drive& d) {
  std::vector<double> e;
  for (size_t i = 0; i < d.truth.size(); ++i)
    e.push_back((t(d.level_xy[i]) - Eigen::Vector2d(d.truth[i].x, d.truth[i].y)).norm());
  std::sort(e.begin(), e.end());
  return e[e.size() / 2];
}

TEST(OdometryAlignment, ExactOdometryGivesTheExactFrame) {
  const Drive d = MakeDrive(0, 0);
  const Similarity2 t = AlignToOdometry(d.level_xy, d.level_yaw, d.odometry);
  EXPECT_NEAR(t.scale, 1 / 0.3, 1e-9);
  EXPECT_LT(MedianError(t, d), 1e-9);
}

TEST(OdometryAlignment, HeadingDriftDoesNotTurnTheWholeDrive) {
  // 0.25 deg per metre over 40 m: the odometry ends 10 degrees off.
  const Drive d = MakeDrive(0.25 * kPi / 180, 0);
  const Similarity2 anchored = AlignToOdometry(d.level_xy, d.level_yaw, d.odometry);
  Eigen::Matrix2Xd src(2, d.truth.size()), dst(2, d.truth.size());
  for (size_t i = 0; i < d.truth.size(); ++i) {
    src.col(i) = d.level_xy[i];
    dst.col(i) = Eigen::Vector2d(d.odometry[i].x, d.odometry[i].y);
  }
  const Similarity2 global = Umeyama(src, dst);
  // The anchor (2 m) averages 0.25 deg of drift: about 0.0044 rad over a 20 m median lever.
  EXPECT_LT(MedianError(anchored, d), 0.15);                   // m
  EXPECT_GT(MedianError(global, d), 5 * MedianError(anchored, d));
}

TEST(OdometryAlignment, ScaleErrorOfTheOdometryRemainsAndAJumpDoesNot) {
  Drive d = MakeDrive(0, 0.02);
  d.odometry[40].x += 5;  // one wild reading
  const Similarity2 t = AlignToOdometry(d.level_xy, d.level_yaw, d.odometry);
  EXPECT_NEAR(t.scale * 0.3, 1.02, 1e-6);  // the odometry's own 2 % is not observable
}

TEST(OdometryAlignment, NeedsMotion) {
  const std::vector<Eigen::Vector2d> xy(3, Eigen::Vector2d(1, 1));
  const std::vector<double> yaw(3, 0.0);
  const std::vector<Pose2> odometry(3, Pose2{0, 0, 0});
  EXPECT_THROW(AlignToOdometry(xy, yaw, odometry), Error);
  EXPECT_THROW(AlignToOdometry({}, {}, {}), Error);
}

}  // namespace
}  // namespace slowmark
