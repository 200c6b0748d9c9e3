#include "poses/tum.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/geometry.h"
#include "core/reproject.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

using testing::TempDirTest;
using testing::WriteText;

class TumTest : public TempDirTest {
 protected:
  // The error of reading `text` as a TUM file ("" when it reads).
  std::string ReadError(const std::string& text) {
    const auto file = root_ / "bad.tum";
    WriteText(file, text);
    try {
      ReadTum(file);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
};

std::vector<TumPose> SomePoses() {
  std::vector<TumPose> poses;
  for (int i = 0; i < 5; ++i) {
    TumPose p;
    p.t = 1.0 / 3.0 + 0.1 * i;
    p.position = Eigen::Vector3d(0.1 * i + 1e-7, -2.0 / 7.0 * i, 0.3333333333333333);
    p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i + 0.1, Eigen::Vector3d(1, 2, 3).normalized()));
    poses.push_back(p);
  }
  return poses;
}

TEST_F(TumTest, RoundTripIsExact) {
  const std::vector<TumPose> poses = SomePoses();
  const auto file = root_ / "out.tum";
  WriteTum(file, poses, "a comment");
  const std::vector<TumPose> back = ReadTum(file);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].t, poses[i].t);
    EXPECT_EQ(back[i].position, poses[i].position);
    EXPECT_EQ(back[i].orientation.coeffs(), poses[i].orientation.coeffs());
  }
  // And the text of what was read is the text written.
  EXPECT_EQ(TumText(back, "a comment"), TumText(poses, "a comment"));
}

TEST_F(TumTest, SkipsCommentsAndBlankLinesAndNormalisesNearUnitQuaternions) {
  const auto file = root_ / "in.tum";
  WriteText(file, "# header\n\n1.0 1 2 3 0 0 0 1.001\n  \n# more\n2.5\t4 5 6 0 0 0.7071068 0.7071068\n");
  std::vector<long> lines;
  const std::vector<TumPose> poses = ReadTum(file, &lines);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(lines, (std::vector<long>{3, 6}));
  EXPECT_NEAR(poses[0].orientation.norm(), 1.0, 1e-15);
  EXPECT_NEAR(poses[0].orientation.w(), 1.0, 1e-15);
  EXPECT_EQ(poses[1].position, Eigen::Vector3d(4, 5, 6));
  EXPECT_NEAR(poses[1].orientation.norm(), 1.0, 1e-15);
}

TEST_F(TumTest, ErrorsNameLineAndField) {
  EXPECT_NE(ReadError("# c\n1 0 0 0 0 0 0 1\n2 0 abc 0 0 0 0 1\n").find("bad.tum:3: field 'y': not a number"),
            std::string::npos);
  EXPECT_NE(ReadError("1 0 0 nan 0 0 0 1\n").find(":1: field 'z': NaN"), std::string::npos);
  EXPECT_NE(ReadError("1 0 0 0 0 0 0 1\n2 inf 0 0 0 0 0 1\n").find(":2: field 'x': must be finite"),
            std::string::npos);
  EXPECT_NE(ReadError("1 0 0 0 0 0 0 1\n\n1 0 0 0 0 0 0 1\n").find(":3: field 't': time not increasing"),
            std::string::npos);
  EXPECT_NE(ReadError("1 0 0 0 0 0 0 2\n").find(":1: field 'qw': quaternion"), std::string::npos);
  EXPECT_NE(ReadError("1 0 0 0 0 0 0\n").find(":1: field 'qw': missing field"), std::string::npos);
  EXPECT_NE(ReadError("1 0 0 0 0 0 0 1 9\n").find(":1: field 'column 9': extra field"),
            std::string::npos);
  EXPECT_NE(ReadError("# only a comment\n").find("no pose"), std::string::npos);
}

TEST(TumFrames, BodyAndCameraGiveTheSamePose2ForOnePhysicalPose) {
  const Pose2 robot{3.5, -1.25, 2.4};
  // A camera pitched down 15 degrees, and one looking up (an upward fisheye, pitch 90).
  for (double pitch : {-15.0 * kPi / 180, 0.0, 0.5 * kPi}) {
    const Eigen::Matrix3d robot_from_camera = ViewRotation(0.0, pitch);
    const TumPose body = TumFromGroundPose(7.0, robot, TrajectoryFrame::kBody, robot_from_camera, 0.4);
    const TumPose camera =
        TumFromGroundPose(7.0, robot, TrajectoryFrame::kCamera, robot_from_camera, 0.4);
    EXPECT_EQ(camera.position.z(), 0.4);
    // The camera pose is the body pose composed with the mounting.
    EXPECT_TRUE(camera.orientation.toRotationMatrix().isApprox(
        body.orientation.toRotationMatrix() * robot_from_camera, 1e-12));
    const Pose2 from_body = GroundPoseFromTum(body, TrajectoryFrame::kBody, robot_from_camera);
    const Pose2 from_camera = GroundPoseFromTum(camera, TrajectoryFrame::kCamera, robot_from_camera);
    for (const Pose2& p : {from_body, from_camera}) {
      EXPECT_NEAR(p.x, robot.x, 1e-12);
      EXPECT_NEAR(p.y, robot.y, 1e-12);
      EXPECT_NEAR(WrapAngle(p.yaw - robot.yaw), 0.0, 1e-12) << "pitch " << pitch;
    }
  }
}

TEST(TumFrames, KittiStyleCameraLookingAlongWorldXHasYawZero) {
  // Camera z forward along world x, camera y down along world -z, camera x right = world -y.
  Eigen::Matrix3d world_from_camera;
  world_from_camera.col(0) = Eigen::Vector3d(0, -1, 0);
  world_from_camera.col(1) = Eigen::Vector3d(0, 0, -1);
  world_from_camera.col(2) = Eigen::Vector3d(1, 0, 0);
  TumPose p;
  p.position = Eigen::Vector3d(1, 2, 1.65);
  p.orientation = Eigen::Quaterniond(world_from_camera);
  const Pose2 g = GroundPoseFromTum(p, TrajectoryFrame::kCamera, CameraFromRobotForward().transpose());
  EXPECT_NEAR(g.yaw, 0.0, 1e-12);
  EXPECT_EQ(g.x, 1);
  EXPECT_EQ(g.y, 2);
  // Read as a body pose, the same rotation's x axis points to world -y: yaw -90 degrees.
  EXPECT_NEAR(GroundPoseFromTum(p, TrajectoryFrame::kBody, Eigen::Matrix3d::Identity()).yaw,
              -0.5 * kPi, 1e-12);
}

TEST(TumFrames, FrameNames) {
  EXPECT_EQ(TrajectoryFrameFromString("body"), TrajectoryFrame::kBody);
  EXPECT_EQ(TrajectoryFrameFromString("camera"), TrajectoryFrame::kCamera);
  EXPECT_EQ(ToString(TrajectoryFrame::kCamera), "camera");
  EXPECT_THROW(TrajectoryFrameFromString("world"), UsageError);
}

TEST_F(TumTest, WriteRejectsNonIncreasingTime) {
  std::vector<TumPose> poses = SomePoses();
  poses[2].t = poses[1].t;
  EXPECT_THROW(WriteTum(root_ / "x.tum", poses), Error);
  EXPECT_FALSE(std::filesystem::exists(root_ / "x.tum"));
}

}  // namespace
}  // namespace slowmark
