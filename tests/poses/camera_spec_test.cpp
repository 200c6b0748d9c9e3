// Camera spec strings (poses/camera_spec.h); the calibration files are tested through the
// import (recording_import_test.cpp).
#include "poses/camera_spec.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/geometry.h"

namespace slowmark {
namespace {

TEST(CameraSpec, ParsesEachModelAndNamesBadFields) {
  const CameraModel p = ParseCameraSpec("pinhole:718.856,718.856,607.1928,185.2157", 1241, 376);
  EXPECT_EQ(p.type, CameraModelType::kPinhole);
  EXPECT_EQ(p.cx, 607.1928);
  EXPECT_NO_THROW(ParseCameraSpec("pinhole:700,700,600,180,0,0,0,0", 1241, 376));
  const CameraModel f = ParseCameraSpec("fisheye:300,300,640,480,0.1,0.01,0,0", 1280, 960);
  EXPECT_EQ(f.k[1], 0.01);
  const CameraModel a = ParseCameraSpec("panorama:60", 1440, 240);
  EXPECT_NEAR(a.vertical_fov, kPi / 3, 1e-15);
  const auto message = [](const std::string& spec) {
    try {
      ParseCameraSpec(spec, 100, 100);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("pinhole:1,2,x,4").find("field 'cx'"), std::string::npos);
  EXPECT_NE(message("pinhole:1,2,3").find("expected fx,fy,cx,cy"), std::string::npos);
  EXPECT_NE(message("fisheye:1,2,3,4").find("got 4 numbers"), std::string::npos);
  EXPECT_NE(message("orthographic:1").find("unknown model"), std::string::npos);
  EXPECT_NE(message("panorama:0").find("VFOV_DEG"), std::string::npos);
  EXPECT_NE(message("pinhole:-1,1,50,50").find("pinhole"), std::string::npos);
  EXPECT_NE(message("pinhole:100,100,50,50,0.1,0").find("got 6 numbers"), std::string::npos);
  const CameraModel d = ParseCameraSpec("pinhole:100,100,50,50,0.1,-0.01,0.001,0.002", 100, 100);
  EXPECT_EQ(d.distortion[0], 0.1);
  EXPECT_EQ(d.distortion[3], 0.002);
  EXPECT_EQ(d.distortion[4], 0.0);
  EXPECT_EQ(ParseCameraSpec("pinhole:100,100,50,50,0,0,0,0,0.03", 100, 100).distortion[4], 0.03);
}

}  // namespace
}  // namespace slowmark
