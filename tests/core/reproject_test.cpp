#include "core/reproject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/recording.h"
#include "core/truth.h"
#include "tests/core/sample_recording.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = kPi / 180.0;

// A smooth world pattern over robot-frame directions, fine enough that a half-pixel
// misregistration costs several grey levels.
double Pattern(const Eigen::Vector3d& d_in_robot) {
  const Eigen::Vector3d d = d_in_robot.normalized();
  const double lon = std::atan2(d.y(), d.x()), lat = std::asin(d.z());
  return 128 + 60 * std::sin(12 * lon) * std::cos(9 * lat) + 40 * std::cos(5 * lon + 7 * lat);
}

// The image a camera mounted with robot_from_camera would see of Pattern.
cv::Mat Render(const CameraModel& camera, const Eigen::Matrix3d& robot_from_camera) {
  cv::Mat image(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u)
      image.at<float>(v, u) =
          float(Pattern(robot_from_camera * camera.Unproject(Eigen::Vector2d(u, v))));
  return image;
}

// Mean and max absolute difference over pixels whose source lies inside the input image.
struct Diff {
  double mean = 0, max = 0;
  int valid = 0;
};
Diff Compare(const cv::Mat& a, const cv::Mat& b, const RemapTable& t, const CameraModel& from) {
  Diff d;
  double sum = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      const double x = t.map_x.at<float>(v, u) - t.wrap_columns, y = t.map_y.at<float>(v, u);
      const bool inside = y >= 0 && y <= from.height - 1 &&
                          (t.wrap_columns > 0 || (x >= 0 && x <= from.width - 1));
      if (!inside) continue;
      const double e = std::abs(a.at<float>(v, u) - b.at<float>(v, u));
      sum += e;
      d.max = std::max(d.max, e);
      ++d.valid;
    }
  d.mean = d.valid ? sum / d.valid : 1e9;
  return d;
}

const Eigen::Matrix3d kForward = CameraFromRobotForward().transpose();

// A fisheye looking straight up: camera z -> robot z, image down (camera y) -> robot forward.
Eigen::Matrix3d UpwardFisheyeMount() {
  Eigen::Matrix3d r;
  r << 0, 1, 0,  //
      -1, 0, 0,  //
      0, 0, 1;
  return r;
}

TEST(ViewRotation, ForwardAndSideways) {
  EXPECT_TRUE(ViewRotation(0, 0).isApprox(kForward));
  const Eigen::Vector3d axis_left = ViewRotation(90 * kDeg, 0) * Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(axis_left.isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << axis_left.transpose();
  const Eigen::Vector3d axis_up = ViewRotation(0, 30 * kDeg) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis_up.z(), std::sin(30 * kDeg), 1e-12);
  EXPECT_NEAR(axis_up.x(), std::cos(30 * kDeg), 1e-12);
  // Upright: the camera's x axis (image right) stays horizontal.
  EXPECT_NEAR((ViewRotation(1.0, 0.4) * Eigen::Vector3d::UnitX()).z(), 0, 1e-12);
}

TEST(Reproject, PanoramaToPinholeMatchesDirectRendering) {
  const CameraModel pano = CameraModel::Panorama(1440, 360, 90 * kDeg);
  const cv::Mat source = Render(pano, kForward);
  for (double yaw_deg : {0.0, 37.0, 180.0, -170.0}) {  // 180 and -170 straddle the seam
    const CameraModel pinhole = CameraModel::Pinhole(200, 150, 70 * kDeg);
    const Eigen::Matrix3d mount = ViewRotation(yaw_deg * kDeg, 10 * kDeg);
    const RemapTable t = BuildRemapTable(pano, kForward, pinhole, mount);
    const Diff d = Compare(ApplyRemapTable(source, t), Render(pinhole, mount), t, pano);
    EXPECT_EQ(d.valid, 200 * 150) << yaw_deg;
    EXPECT_LT(d.mean, 0.5) << yaw_deg;
    EXPECT_LT(d.max, 3.0) << yaw_deg;
  }
}

TEST(Reproject, HalfPixelShiftWouldBeCaught) {
  // Guards the tolerance above: the same comparison with the map shifted by half a pixel fails.
  const CameraModel pano = CameraModel::Panorama(1440, 360, 90 * kDeg);
  const CameraModel pinhole = CameraModel::Pinhole(200, 150, 70 * kDeg);
  RemapTable t = BuildRemapTable(pano, kForward, pinhole, kForward);
  t.map_x += 0.5;
  const Diff d =
      Compare(ApplyRemapTable(Render(pano, kForward), t), Render(pinhole, kForward), t, pano);
  EXPECT_GT(d.mean, 0.5);
}

TEST(Reproject, UpwardFisheyeToPanorama) {
  const CameraModel fisheye =
      CameraModel::Fisheye(400, 400, 110, 110, 199.5, 199.5, {0.02, -0.004, 0, 0});
  const Eigen::Matrix3d mount = UpwardFisheyeMount();
  const cv::Mat source = Render(fisheye, mount);
  // The horizon band from 5 to 65 degrees up, which this lens sees all around.
  const CameraModel pano = CameraModel::Panorama(720, 120, 60 * kDeg, 35 * kDeg);
  const RemapTable t = BuildRemapTable(fisheye, mount, pano, kForward);
  const Diff d = Compare(ApplyRemapTable(source, t), Render(pano, kForward), t, fisheye);
  EXPECT_EQ(d.valid, 720 * 120);
  EXPECT_LT(d.mean, 0.5);
  EXPECT_LT(d.max, 4.0);
}

TEST(Reproject, DistortedPinholeToIdealPinhole) {
  // A webcam-like barrel lens, undistorted into an ideal pinhole of a narrower view.
  const CameraModel lens = CameraModel::PinholeWithDistortion(320, 240, 250, 251, 160.7, 119.2,
                                                              {-0.28, 0.07, 1e-4, -2e-4, 0});
  const CameraModel ideal = CameraModel::Pinhole(240, 180, 60 * kDeg);
  const RemapTable t = BuildRemapTable(lens, kForward, ideal, kForward);
  const Diff d = Compare(ApplyRemapTable(Render(lens, kForward), t), Render(ideal, kForward), t,
                         lens);
  EXPECT_EQ(d.valid, 240 * 180);
  EXPECT_LT(d.mean, 0.5);
  EXPECT_LT(d.max, 3.0);
  // Ignoring the distortion misregisters by pixels: the same map for the ideal lens fails.
  CameraModel no_lens = lens;
  no_lens.distortion = {0, 0, 0, 0, 0};
  const RemapTable wrong = BuildRemapTable(no_lens, kForward, ideal, kForward);
  EXPECT_GT(Compare(ApplyRemapTable(Render(lens, kForward), wrong), Render(ideal, kForward), wrong,
                    lens).mean, 2.0);
}

TEST(Reproject, PinholeToPanoramaLeavesUnseenBlack) {
  const CameraModel pinhole = CameraModel::Pinhole(320, 240, 90 * kDeg);
  const CameraModel pano = CameraModel::Panorama(360, 60, 60 * kDeg);
  const RemapTable t = BuildRemapTable(pinhole, kForward, pano, kForward);
  const cv::Mat out = ApplyRemapTable(cv::Mat(240, 320, CV_8UC1, cv::Scalar(200)), t);
  EXPECT_EQ(out.at<uchar>(30, 0), 0);      // straight behind: not seen
  EXPECT_EQ(out.at<uchar>(30, 180), 200);  // straight ahead
  const Diff d = Compare(ApplyRemapTable(Render(pinhole, kForward), t), Render(pano, kForward), t,
                         pinhole);
  EXPECT_GT(d.valid, 60 * 60);
  EXPECT_LT(d.mean, 0.5);
}

TEST(Reproject, IdentityIsExact) {
  const CameraModel pano = CameraModel::Panorama(256, 64, 60 * kDeg);
  cv::Mat image = testing::SampleImage(3, 256, 64);
  const RemapTable t = BuildRemapTable(pano, kForward, pano, kForward);
  EXPECT_LE(cv::norm(ApplyRemapTable(image, t), image, cv::NORM_INF), 1.0);
}

TEST(ReprojectOptions, DefaultsPassCheck) {
  ReprojectOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.OutputCamera().width, 1440);
  o.to = CameraModelType::kPinhole;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.OutputCamera().width, 640);
}

TEST(ReprojectOptions, BadValuesThrowUsageError) {
  ReprojectOptions o;
  o.to = CameraModelType::kFisheye;
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.yaws = {0, 1};  // a panorama has one heading
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.fov = 100 * kDeg;
  o.elevation = 60 * kDeg;  // 10..110 deg: beyond the zenith
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.to = CameraModelType::kPinhole;
  o.fov = 180 * kDeg;
  EXPECT_THROW(o.Check(), UsageError);
}

class ReprojectRecordingTest : public testing::TempDirTest {};

TEST_F(ReprojectRecordingTest, PanoramaResizeKeepsTruthScaled) {
  testing::WriteSampleRecording(root_ / "in");
  ReprojectOptions o;
  o.width = 128;
  o.height = 32;
  o.fov = 1.0;  // as the sample recording
  o.image_extension = ".png";
  ProgressOptions quiet;
  quiet.quiet = true;
  const ReprojectReport r = ReprojectRecording(root_ / "in", root_ / "out", o, quiet);
  EXPECT_TRUE(r.truth_copied);
  const Recording in = ReadRecording(root_ / "in"), out = ReadRecording(root_ / "out");
  ASSERT_EQ(out.frames.size(), in.frames.size());
  EXPECT_EQ(out.frames[2].truth->x, in.frames[2].truth->x);
  EXPECT_EQ(out.frames[2].zone, in.frames[2].zone);
  EXPECT_EQ(out.info.camera.width, 128);
  EXPECT_EQ(out.info.source["tool"], "slowmark reproject");
  const auto truth_in = ReadTruth(root_ / "in" / "truth.csv");
  const auto truth_out = ReadTruth(root_ / "out" / "truth.csv");
  ASSERT_EQ(truth_out.size(), truth_in.size());
  EXPECT_NEAR(truth_out[0].box.x, truth_in[0].box.x * 2 + 0.5, 0.01);  // (x+0.5)*2-0.5
  EXPECT_NEAR(truth_out[0].box.w, truth_in[0].box.w * 2, 0.01);
  EXPECT_NEAR(truth_out[0].box.h, truth_in[0].box.h * 2, 0.01);
}

TEST_F(ReprojectRecordingTest, PinholeViewsDropTruth) {
  testing::WriteSampleRecording(root_ / "in");
  ReprojectOptions o;
  o.to = CameraModelType::kPinhole;
  o.width = 40;
  o.height = 30;
  o.yaws = {0, 90 * kDeg, 180 * kDeg};
  ProgressOptions quiet;
  quiet.quiet = true;
  const ReprojectReport r = ReprojectRecording(root_ / "in", root_ / "out", o, quiet);
  EXPECT_FALSE(r.truth_copied);
  EXPECT_NE(r.truth_note.find("dropped"), std::string::npos);
  EXPECT_EQ(r.views, 3u);
  EXPECT_FALSE(fs::exists(root_ / "out" / "truth.csv"));
  EXPECT_TRUE(fs::exists(root_ / "out" / "views" / "2" / "000014.jpg"));
  EXPECT_TRUE(fs::exists(root_ / "out" / "views" / "views.json"));
  const Recording out = ReadRecording(root_ / "out");
  EXPECT_EQ(out.info.camera.type, CameraModelType::kPinhole);
  EXPECT_TRUE(out.has_odometry);
}

TEST_F(ReprojectRecordingTest, RefusesExistingOutput) {
  testing::WriteSampleRecording(root_ / "in");
  fs::create_directories(root_ / "out");
  EXPECT_THROW(ReprojectRecording(root_ / "in", root_ / "out", {}), Error);
}

}  // namespace
}  // namespace slowmark
