#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "core/error.h"
#include "core/geometry.h"

namespace slowmark {
namespace {

constexpr double kDeg = kPi / 180.0;

std::vector<CameraModel> AllModels() {
  return {CameraModel::Panorama(1440, 240, 60 * kDeg),
          CameraModel::Panorama(360, 100, 90 * kDeg, 20 * kDeg),
          CameraModel::Pinhole(640, 480, 90 * kDeg),
          CameraModel::Fisheye(800, 800, 300, 302, 401.5, 398.5, {0.05, -0.01, 0.002, -0.0003})};
}

TEST(CameraModel, DefaultsPassCheck) {
  EXPECT_NO_THROW(CameraModel().Check());
  EXPECT_EQ(CameraModel().type, CameraModelType::kPanorama);
  for (const CameraModel& c : AllModels()) EXPECT_NO_THROW(c.Check()) << ToString(c.type);
}

TEST(CameraModel, CheckRejectsBadValues) {
  CameraModel c;
  c.width = 0;
  EXPECT_THROW(c.Check(), UsageError);
  c = CameraModel::Pinhole(64, 48, 1.0);
  c.fx = -1;
  EXPECT_THROW(c.Check(), UsageError);
  c = CameraModel::Pinhole(64, 48, 1.0);
  c.cx = std::nan("");
  EXPECT_THROW(c.Check(), UsageError);
  c = CameraModel();
  c.center_elevation = 70 * kDeg;  // 40..100 deg: past the zenith
  EXPECT_THROW(c.Check(), UsageError);
}

TEST(CameraModel, PixelRoundTripAllModels) {
  for (const CameraModel& c : AllModels()) {
    for (double v = 0; v < c.height; v += c.height / 7.0)
      for (double u = -0.5; u < c.width - 0.5; u += c.width / 13.0) {
        const Eigen::Vector3d ray = c.Unproject({u, v});
        EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
        Eigen::Vector2d p;
        ASSERT_TRUE(c.Project(ray, &p)) << ToString(c.type) << " " << u << "," << v;
        EXPECT_NEAR(p.x(), u, 1e-7) << ToString(c.type) << " v=" << v;
        EXPECT_NEAR(p.y(), v, 1e-7) << ToString(c.type) << " u=" << u;
      }
  }
}

TEST(CameraModel, RayRoundTripAllModels) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (const CameraModel& c : AllModels()) {
    int tested = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d ray = Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
      Eigen::Vector2d p;
      if (!c.Project(ray, &p) || !c.Contains(p)) continue;
      ++tested;
      EXPECT_LT((c.Unproject(p) - ray).norm(), 1e-9) << ToString(c.type);
    }
    EXPECT_GT(tested, 50) << ToString(c.type);
  }
}

TEST(CameraModel, PanoramaForwardIsTheMiddleColumn) {
  const CameraModel c = CameraModel::Panorama(1440, 240, 60 * kDeg);
  Eigen::Vector2d p;
  ASSERT_TRUE(c.Project({0, 0, 1}, &p));
  EXPECT_NEAR(p.x(), 719.5, 1e-9);
  EXPECT_NEAR(p.y(), 119.5, 1e-9);
  ASSERT_TRUE(c.Project({1, 0, 0}, &p));  // camera right = 90 deg to the right
  EXPECT_NEAR(p.x(), 1079.5, 1e-9);
  ASSERT_TRUE(c.Project({0, -1, std::sqrt(3.0)}, &p));  // 30 deg up: the top edge
  EXPECT_NEAR(p.y(), -0.5, 1e-9);
}

TEST(CameraModel, PanoramaSeam) {
  const CameraModel c = CameraModel::Panorama(1440, 240, 60 * kDeg);
  const double eps = 1e-6;
  Eigen::Vector2d left, right, behind;
  // Just right of straight behind (x > 0) lands at the right edge, just left at the left.
  ASSERT_TRUE(c.Project({eps, 0, -1}, &right));
  ASSERT_TRUE(c.Project({-eps, 0, -1}, &left));
  ASSERT_TRUE(c.Project({0, 0, -1}, &behind));
  EXPECT_TRUE(c.Contains(right));
  EXPECT_TRUE(c.Contains(left));
  EXPECT_TRUE(c.Contains(behind));
  EXPECT_NEAR(right.x(), 1439.5, 1e-3);
  EXPECT_NEAR(left.x(), -0.5, 1e-3);
  EXPECT_LT(right.x(), 1439.5);
  EXPECT_GE(left.x(), -0.5);
  // Both unproject back to (almost) straight behind, on either side.
  EXPECT_LT((c.Unproject(right) - Eigen::Vector3d(eps, 0, -1).normalized()).norm(), 1e-9);
  EXPECT_LT((c.Unproject(left) - Eigen::Vector3d(-eps, 0, -1).normalized()).norm(), 1e-9);
  // u wraps: u and u + width are the same column.
  for (double u : {-0.5, -0.3, 0.0, 700.25, 1439.4}) {
    EXPECT_LT((c.Unproject({u, 50}) - c.Unproject({u + 1440, 50})).norm(), 1e-9) << u;
    EXPECT_LT((c.Unproject({u, 50}) - c.Unproject({u - 1440, 50})).norm(), 1e-9) << u;
  }
}

TEST(CameraModel, WrapU) {
  const CameraModel c = CameraModel::Panorama(1440, 240, 60 * kDeg);
  EXPECT_DOUBLE_EQ(c.WrapU(1439.5), -0.5);
  EXPECT_DOUBLE_EQ(c.WrapU(-0.5), -0.5);
  EXPECT_DOUBLE_EQ(c.WrapU(-1.0), 1439.0);
  EXPECT_DOUBLE_EQ(c.WrapU(2880.25), 0.25);
  EXPECT_DOUBLE_EQ(c.WrapU(-2880.0 + 3.0), 3.0);
  const double w = c.WrapU(-0.5 - 1e-17);  // rounds to the seam; must stay in range
  EXPECT_GE(w, -0.5);
  EXPECT_LT(w, 1439.5);
  EXPECT_NEAR(c.PixelsPerRadian(), 1440 / (2 * kPi), 1e-12);
}

TEST(CameraModel, PinholeRejectsPointsBehind) {
  const CameraModel c = CameraModel::Pinhole(640, 480, 90 * kDeg);
  Eigen::Vector2d p;
  EXPECT_FALSE(c.Project({0, 0, -1}, &p));
  EXPECT_FALSE(c.Project({0.3, 0.1, -0.01}, &p));
  EXPECT_FALSE(c.Project({1, 0, 0}, &p));  // in the image plane
  EXPECT_FALSE(c.Project({0, 0, 0}, &p));
  ASSERT_TRUE(c.Project({1, 0, 1}, &p));  // 45 deg right: the right edge at 90 deg fov
  EXPECT_NEAR(p.x(), 639.5, 1e-9);
}

TEST(CameraModel, FisheyeAgreesWithOpenCv) {
  const CameraModel c =
      CameraModel::Fisheye(800, 800, 230, 232, 401.5, 398.5, {0.05, -0.01, 0.002, -0.0003});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-2, 2);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(uni(rng), uni(rng), 0.05 + std::abs(uni(rng)));
  std::vector<cv::Point2d> expected;
  const cv::Matx33d k(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Vec4d d(c.k[0], c.k[1], c.k[2], c.k[3]);
  cv::fisheye::projectPoints(points, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d);
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d p;
    ASSERT_TRUE(c.Project({points[i].x, points[i].y, points[i].z}, &p));
    EXPECT_NEAR(p.x(), expected[i].x, 1e-6) << i;
    EXPECT_NEAR(p.y(), expected[i].y, 1e-6) << i;
  }
}

TEST(CameraModel, FisheyeSeesBeyondNinetyDegrees) {
  const CameraModel c = CameraModel::Fisheye(800, 800, 200, 200, 399.5, 399.5, {0, 0, 0, 0});
  Eigen::Vector2d p;
  ASSERT_TRUE(c.Project({1, 0, -0.2}, &p));  // 101 deg off axis
  const double theta = std::atan2(1, -0.2);
  EXPECT_NEAR(p.x(), 399.5 + 200 * theta, 1e-9);
  EXPECT_LT((c.Unproject(p) - Eigen::Vector3d(1, 0, -0.2).normalized()).norm(), 1e-9);
}

TEST(CameraModel, FisheyeRejectsFoldedRange) {
  // theta_d = theta (1 - 0.3 theta^2) stops increasing at theta = 1/sqrt(0.9) ~ 60.9 deg.
  const CameraModel c = CameraModel::Fisheye(400, 400, 100, 100, 199.5, 199.5, {-0.3, 0, 0, 0});
  Eigen::Vector2d p;
  EXPECT_TRUE(c.Project({std::tan(50 * kDeg), 0, 1}, &p));
  EXPECT_FALSE(c.Project({std::tan(70 * kDeg), 0, 1}, &p));
}

TEST(CameraModel, FisheyeBeyondItsLargestRadius) {
  // theta_d peaks near 2.4 rad at theta ~ 2.5 rad; a pixel farther out has no ray and
  // unprojects to the edge of the range, which projects inside the peak radius.
  const CameraModel c =
      CameraModel::Fisheye(800, 800, 230, 232, 401.5, 398.5, {0.05, -0.01, 0.002, -0.0003});
  const Eigen::Vector3d edge = c.Unproject({-0.5, 0});
  Eigen::Vector2d p;
  ASSERT_TRUE(c.Project(edge, &p));
  const double r = std::hypot((p.x() - c.cx) / c.fx, (p.y() - c.cy) / c.fy);
  EXPECT_LT(r, std::hypot(402.0 / 230, 398.5 / 232));
  EXPECT_GT(r, 2.3);
}

TEST(CameraModel, JsonRoundTrip) {
  for (const CameraModel& c : AllModels()) {
    const CameraModel back = CameraModel::FromJson(c.ToJson(), "x.json");
    EXPECT_EQ(back.ToJson(), c.ToJson());
    EXPECT_EQ(back.type, c.type);
    EXPECT_EQ(back.width, c.width);
    EXPECT_EQ(back.k, c.k);
  }
  EXPECT_EQ(CameraModel::Pinhole(64, 48, 1).ToJson().count("k"), 0u);
}

TEST(CameraModel, JsonErrorsNameTheField) {
  nlohmann::json j = CameraModel::Pinhole(64, 48, 1.0).ToJson();
  j.erase("fy");
  try {
    CameraModel::FromJson(j, "rec/recording.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "camera.fy");
    EXPECT_EQ(e.file(), "rec/recording.json");
  }
  j = CameraModel().ToJson();
  j["width"] = 64.5;
  EXPECT_THROW(CameraModel::FromJson(j, "f"), Error);
  j["width"] = -3;
  EXPECT_THROW(CameraModel::FromJson(j, "f"), Error);
  j = CameraModel::Fisheye(64, 64, 20, 20, 31.5, 31.5, {0, 0, 0, 0}).ToJson();
  j["k"] = {0, 0, 0};
  EXPECT_THROW(CameraModel::FromJson(j, "f"), Error);
  j = CameraModel().ToJson();
  j["model"] = "orthographic";
  EXPECT_THROW(CameraModel::FromJson(j, "f"), Error);
}

TEST(CameraModel, ModelNames) {
  for (auto t : {CameraModelType::kPanorama, CameraModelType::kPinhole, CameraModelType::kFisheye})
    EXPECT_EQ(CameraModelTypeFromString(ToString(t)), t);
  EXPECT_THROW(CameraModelTypeFromString("Panorama"), UsageError);
}

}  // namespace
}  // namespace slowmark
