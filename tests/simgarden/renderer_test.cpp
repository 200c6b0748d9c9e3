#include "tools/simgarden/renderer.h"

#include <gtest/gtest.h>

#include "tools/simgarden/builder.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::sim {
namespace {

CameraPose Looking(const Vec2& at, double yaw) {
  CameraPose pose;
  pose.position = Vec3(at.x(), at.y(), 0.3);
  pose.world_from_camera = YawRotation(yaw) * CameraFromRobotForward().transpose();
  return pose;
}

// A wall facing -y at y = 5 with a landmark region on it, optionally a box in front.
Scene WallScene(bool blocker) {
  Scene s;
  s.lawn = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  s.extent_min = {-10, -10};
  s.extent_max = {10, 10};
  SceneBuilder b(&s);
  const int paint = b.Surf(Material::kPaint, {0.6f, 0.6f, 0.6f});
  b.Box({0, 5.1, 0}, {6, 0.2, 2}, 0, paint);
  const Facade f = b.FaceOf({0, 5.1, 0}, {6, 0.2, 2}, 0, Side::kFront);
  b.Landmark(f, 0, 0, "patch", 2.5, 0.2, 1.0, 0.8);
  if (blocker) b.Box({0, 2.5, 0}, {1.5, 0.3, 1.5}, 0, paint);
  return s;
}

TEST(Renderer, OccludedLandmarkIsMarkedInvisible) {
  const CameraModel camera = SimulateOptions().Camera();
  const CameraPose pose = Looking({0, 0}, kPi / 2);
  for (bool blocker : {false, true}) {
    const Scene s = WallScene(blocker);
    const Renderer r(s, MakeLighting("overcast"));
    const LandmarkRegion& lm = s.landmarks[0];
    EXPECT_EQ(RegionVisible(r, camera, pose, lm.Corners(), lm.normal, 0), !blocker);
  }
}

TEST(Renderer, BackFacingRegionIsInvisible) {
  const Scene s = WallScene(false);
  const Renderer r(s, MakeLighting("overcast"));
  const LandmarkRegion& lm = s.landmarks[0];
  EXPECT_FALSE(RegionVisible(r, SimulateOptions().Camera(), Looking({0, 8}, -kPi / 2), lm.Corners(), lm.normal, 0));
}

TEST(Renderer, SameSeedRendersIdenticalImages) {
  SceneOptions so;
  so.name = "small";
  so.dynamic = true;
  const Scene s = BuildScene(so);
  const Renderer r(s, MakeLighting("sunny"));
  const CameraModel camera = CameraModel::Panorama(360, 60, kPi / 3);
  SensorOptions sensor;
  sensor.noise_seed = 5;
  const CameraPose pose = Looking({5, 3}, 0.3);
  const cv::Mat a = r.Develop(r.RenderRadiance(camera, pose, 2.0, 1), sensor);
  const cv::Mat b = r.Develop(r.RenderRadiance(camera, pose, 2.0, 1, false), sensor);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  sensor.noise_seed = 6;
  const cv::Mat c = r.Develop(r.RenderRadiance(camera, pose, 2.0, 1), sensor);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(Renderer, BoxCrossingTheSeamExtendsPastTheWidth) {
  const CameraModel camera = CameraModel::Panorama(1440, 240, kPi / 3);
  // Looking along +x the seam is straight behind (-x): a quad there straddles it.
  const CameraPose pose = Looking({0, 0}, 0);
  const std::vector<Vec3> quad = {{-3, 0.4, 0.2}, {-3, -0.4, 0.2}, {-3, -0.4, 0.8}, {-3, 0.4, 0.8}};
  Box box;
  ASSERT_TRUE(ProjectBox(camera, pose, quad, 4, &box));
  EXPECT_LT(box.x, 1440);
  EXPECT_GT(box.x + box.w, 1440);
  EXPECT_NEAR(box.w, 2 * std::atan(0.4 / 3) / (2 * kPi) * 1440, 1.0);
}

TEST(Renderer, ConditionsChangeTheLight) {
  SceneOptions so;
  const Scene s = BuildScene(so);
  const CameraModel camera = CameraModel::Panorama(360, 60, kPi / 3, 10 * kPi / 180);
  const CameraPose pose = Looking({9, 9}, 0);
  SensorOptions sensor;
  sensor.noise = false;
  std::vector<double> mean;
  std::vector<cv::Mat> images;
  for (const std::string& c : ConditionNames()) {
    const Renderer r(s, MakeLighting(c));
    images.push_back(r.Develop(r.RenderRadiance(camera, pose, 0, 1), sensor));
    const cv::Scalar m = cv::mean(images.back());
    mean.push_back((m[0] + m[1] + m[2]) / 3);
  }
  // sunny, overcast, evening, dusk: dusk is the darkest, and no two look alike (mean absolute
  // difference per pixel and channel of at least 3 levels of 255).
  EXPECT_LT(mean[3], std::min({mean[0], mean[1], mean[2]}));
  for (size_t i = 0; i < images.size(); ++i)
    for (size_t j = i + 1; j < images.size(); ++j) {
      const double mad = cv::norm(images[i], images[j], cv::NORM_L1) / double(images[i].total() * 3);
      EXPECT_GT(mad, 3.0) << ConditionNames()[i] << " vs " << ConditionNames()[j];
    }
}

}  // namespace
}  // namespace slowmark::sim
