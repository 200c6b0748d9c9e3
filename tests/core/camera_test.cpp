#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <random>

#include "core/error.h"
#include "core/geometry.h"

namespace slowmark {
namespace {

constexpr double kDeg = kPi / 180.0;

// Realistic lenses: a webcam-like barrel lens, and one like KITTI's raw (unrectified) colour
// cameras, 1392 x 512, whose five coefficients (k3 != 0) put the image corners near the fold.
CameraModel WebcamLikePinhole() {
  return CameraModel::PinholeWithDistortion(640, 480, 500, 502, 321.3, 238.7,
                                            {-0.28, 0.07, 1e-4, -2e-4, 0});
}
CameraModel KittiLikePinhole() {
  return CameraModel::PinholeWithDistortion(1392, 512, 984.2439, 980.8141, 690.0, 233.1966,
                                            {-0.3728755, 0.2037299, 2.219027e-3, 1.383707e-3,
                                             -0.07233722});
}

// A grid of rays whose undistorted image-plane points (x/z, y/z) cover the camera's image
// (the image's corners, unprojected, bound the grid), plus a margin.
std::vector<Eigen::Vector3d> RayGrid(const CameraModel& c, int n) {
  double x_max = 0, y_max = 0;
  for (double u : {-0.5, c.width - 0.5})
    for (double v : {-0.5, c.height - 0.5}) {
      const Eigen::Vector3d r = c.Unproject({u, v});
      x_max = std::max(x_max, std::abs(r.x() / r.z()));
      y_max = std::max(y_max, std::abs(r.y() / r.z()));
    }
  std::vector<Eigen::Vector3d> rays;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      rays.emplace_back(x_max * (2.0 * i / n - 1), y_max * (2.0 * j / n - 1), 1.0);
  return rays;
}

std::vector<CameraModel> AllModels() {
  return {CameraModel::Panorama(1440, 240, 60 * kDeg),
          CameraModel::Panorama(360, 100, 90 * kDeg, 20 * kDeg),
          CameraModel::Pinhole(640, 480, 90 * kDeg),
          WebcamLikePinhole(),
          KittiLikePinhole(),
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
  c = WebcamLikePinhole();
  c.distortion[4] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(c.Check(), UsageError);
  c = WebcamLikePinhole();
  c.distortion[2] = std::nan("");
  EXPECT_THROW(c.Check(), UsageError);
  c = CameraModel::Fisheye(64, 64, 20, 20, 31.5, 31.5, {0, 0, 0, 0});
  c.k[1] = std::nan("");
  EXPECT_THROW(c.Check(), UsageError);
  c = CameraModel::Fisheye(64, 64, 20, 20, 31.5, 31.5, {0, 0, 0, 0});
  c.distortion[0] = 0.1;  // the fisheye's lens is k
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

TEST(CameraModel, DistortedPinholeAgreesWithOpenCv) {
  for (const CameraModel& c : {WebcamLikePinhole(), KittiLikePinhole()}) {
    std::vector<cv::Point3d> points;
    for (const Eigen::Vector3d& r : RayGrid(c, 40)) points.emplace_back(r.x(), r.y(), r.z());
    for (const Eigen::Vector3d& r : RayGrid(c, 7))  // farther away, not unit depth
      points.emplace_back(3.5 * r.x(), 3.5 * r.y(), 3.5 * r.z());
    std::vector<cv::Point2d> expected;
    const cv::Matx33d k(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    const std::vector<double> d(c.distortion.begin(), c.distortion.end());
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, expected);
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d p;
      ASSERT_TRUE(c.Project({points[i].x, points[i].y, points[i].z}, &p)) << c.width << " " << i;
      EXPECT_NEAR(p.x(), expected[i].x, 1e-9) << c.width << " " << i;
      EXPECT_NEAR(p.y(), expected[i].y, 1e-9) << c.width << " " << i;
    }
  }
}

TEST(CameraModel, DistortedPinholeRoundTripsAcrossTheImage) {
  for (const CameraModel& c : {WebcamLikePinhole(), KittiLikePinhole()}) {
    double worst_rad = 0, worst_px = 0;
    for (const Eigen::Vector3d& r : RayGrid(c, 60)) {
      const Eigen::Vector3d ray = r.normalized();
      Eigen::Vector2d p;
      ASSERT_TRUE(c.Project(ray, &p));
      worst_rad = std::max(worst_rad, (c.Unproject(p) - ray).norm());
    }
    for (double v = -0.5; v <= c.height - 0.5; v += c.height / 31.0)
      for (double u = -0.5; u <= c.width - 0.5; u += c.width / 37.0) {
        Eigen::Vector2d p;
        ASSERT_TRUE(c.Project(c.Unproject({u, v}), &p)) << u << "," << v;
        worst_px = std::max(worst_px, (p - Eigen::Vector2d(u, v)).norm());
      }
    EXPECT_LT(worst_rad, 1e-9) << c.width;
    EXPECT_LT(worst_px, 1e-9) << c.width;
    // The distortion is not negligible: the corner moves by tens of pixels.
    const Eigen::Vector3d corner = c.Unproject({-0.5, -0.5});
    const double ideal_u = c.fx * corner.x() / corner.z() + c.cx;
    EXPECT_LT(ideal_u, -20) << c.width;
  }
}

TEST(CameraModel, ZeroDistortionIsTheIdealPinholeBitForBit) {
  const CameraModel ideal = CameraModel::Pinhole(640, 480, 70 * kDeg);
  const CameraModel zero = CameraModel::PinholeWithDistortion(
      640, 480, ideal.fx, ideal.fy, ideal.cx, ideal.cy, {0, -0.0, 0, 0, 0});
  EXPECT_FALSE(zero.HasDistortion());
  EXPECT_EQ(zero.ToJson().dump(), ideal.ToJson().dump());
  EXPECT_EQ(zero.ToJson().count("distortion"), 0u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d ray(uni(rng), uni(rng), 0.2 + std::abs(uni(rng)));
    Eigen::Vector2d p;
    ASSERT_TRUE(zero.Project(ray, &p));
    // The formulas of the pinhole before distortion existed.
    EXPECT_EQ(p.x(), ideal.fx * ray.x() / ray.z() + ideal.cx);
    EXPECT_EQ(p.y(), ideal.fy * ray.y() / ray.z() + ideal.cy);
    const Eigen::Vector2d q(uni(rng) * 700, uni(rng) * 500);
    const Eigen::Vector3d back = zero.Unproject(q);
    const Eigen::Vector3d old =
        Eigen::Vector3d((q.x() - ideal.cx) / ideal.fx, (q.y() - ideal.cy) / ideal.fy, 1.0)
            .normalized();
    EXPECT_EQ(back.x(), old.x());
    EXPECT_EQ(back.y(), old.y());
    EXPECT_EQ(back.z(), old.z());
  }
}

TEST(CameraModel, DistortedPinholeRejectsFoldedRange) {
  // r (1 - 0.3 r^2) stops increasing at r = 1/sqrt(0.9) ~ 1.054 (46.5 deg off axis), where it
  // reaches 0.703; OpenCV would put rays beyond it back inside the image.
  const CameraModel c =
      CameraModel::PinholeWithDistortion(400, 400, 100, 100, 199.5, 199.5, {-0.3, 0, 0, 0, 0});
  Eigen::Vector2d p;
  EXPECT_TRUE(c.Project({1.0, 0, 1}, &p));
  EXPECT_FALSE(c.Project({1.1, 0, 1}, &p));
  EXPECT_FALSE(c.Project({0, 2.0, 1}, &p));
  // A pixel farther out than 0.703 * fx from the centre has no ray: the fold's edge.
  const Eigen::Vector3d edge = c.Unproject({199.5 + 90, 199.5});
  EXPECT_NEAR(edge.x() / edge.z(), 1 / std::sqrt(0.9), 1e-6);
  EXPECT_NEAR(edge.y(), 0, 1e-12);
  // With k3 the slope is a cubic in r^2, here 1 - 2.2 r^2 + r^4 + 0.007 r^6: negative for r^2
  // in about (0.65, 1.55) only.
  const CameraModel dip = CameraModel::PinholeWithDistortion(400, 400, 100, 100, 199.5, 199.5,
                                                             {-2.2 / 3, 0.2, 0, 0, 0.001});
  EXPECT_TRUE(dip.Project({0.7, 0, 1}, &p));
  EXPECT_FALSE(dip.Project({1.0, 0, 1}, &p));
  EXPECT_FALSE(dip.Project({2.0, 0, 1}, &p));  // the slope is positive again out here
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
  EXPECT_EQ(CameraModel::Pinhole(64, 48, 1).ToJson().count("distortion"), 0u);
}

TEST(CameraModel, DistortionJsonRoundTrip) {
  const CameraModel c = KittiLikePinhole();
  const nlohmann::json j = c.ToJson();
  ASSERT_TRUE(j.contains("distortion"));
  EXPECT_EQ(j["distortion"].size(), 5u);
  EXPECT_EQ(j["distortion"][4].get<double>(), -0.07233722);
  // Through text, as recording.json stores it.
  const CameraModel back = CameraModel::FromJson(nlohmann::json::parse(j.dump()), "r.json");
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.fx, c.fx);
  EXPECT_EQ(back.ToJson().dump(), j.dump());
  // A camera object written before distortion existed reads as zero and writes unchanged.
  const std::string old_text =
      R"({"cx":319.5,"cy":239.5,"fx":457.1,"fy":457.1,"height":480,"model":"pinhole","width":640})";
  const CameraModel old = CameraModel::FromJson(nlohmann::json::parse(old_text), "old.json");
  EXPECT_EQ(old.distortion, (std::array<double, 5>{{0, 0, 0, 0, 0}}));
  EXPECT_FALSE(old.HasDistortion());
  EXPECT_EQ(old.ToJson().dump(), old_text);
  // An explicit all-zero field is accepted and not written back.
  nlohmann::json zero = nlohmann::json::parse(old_text);
  zero["distortion"] = {0, 0, 0, 0, 0};
  EXPECT_EQ(CameraModel::FromJson(zero, "z.json").ToJson().dump(), old_text);
}

TEST(CameraModel, BadDistortionJsonNamesTheField) {
  const nlohmann::json good = WebcamLikePinhole().ToJson();
  std::vector<nlohmann::json> bad(6, good);
  bad[0]["distortion"] = {-0.28, 0.07, 1e-4, -2e-4};  // 4: OpenCV's short form, not ours
  bad[1]["distortion"] = {-0.28, 0.07, 1e-4, -2e-4, 0, 0};
  bad[2]["distortion"] = {-0.28, "0.07", 1e-4, -2e-4, 0};
  bad[3]["distortion"] = {-0.28, 0.07, std::nan(""), -2e-4, 0};
  bad[4]["distortion"] = -0.28;
  bad[5] = CameraModel::Fisheye(64, 64, 20, 20, 31.5, 31.5, {0, 0, 0, 0}).ToJson();
  bad[5]["distortion"] = {0, 0, 0, 0, 0};  // only the pinhole has it
  for (size_t i = 0; i < bad.size(); ++i) {
    try {
      CameraModel::FromJson(bad[i], "rec/recording.json");
      ADD_FAILURE() << i;
    } catch (const Error& e) {
      EXPECT_EQ(e.field(), "camera.distortion") << i << ": " << e.what();
      EXPECT_EQ(e.file(), "rec/recording.json") << i;
    }
  }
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
