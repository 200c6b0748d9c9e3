// The poses colmap pipeline on synthetic COLMAP models (imported with options.model, so no
// COLMAP run is needed): a model in an arbitrary frame and scale must come back as the truth.
#include "poses/colmap_poses.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/reproject.h"
#include "poses/colmap_model.h"
#include "poses/tum.h"
#include "tests/core/sample_recording.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::TempDirTest;

constexpr double kHeight = 0.3;  // m, camera above the ground

// A robot path: straight (a line) or curved, with odometry = truth.
std::vector<FrameRecord> Path(int n, bool straight) {
  std::vector<FrameRecord> frames;
  for (int i = 0; i < n; ++i) {
    FrameRecord f;
    f.frame = 100 + i;
    f.t = 0.2 * i;
    const double yaw = straight ? 0.4 : 0.4 + 0.15 * i;
    f.truth = straight ? Pose2{1 + 0.3 * i * std::cos(yaw), 2 + 0.3 * i * std::sin(yaw), yaw}
                       : Pose2{3 + 2 * std::cos(0.15 * i), 4 + 2 * std::sin(0.15 * i), yaw + kPi / 2};
    f.odom = f.truth;
    frames.push_back(f);
  }
  return frames;
}

fs::path WriteRecording(const fs::path& dir, const CameraModel& camera,
                        std::vector<FrameRecord> frames) {
  RecordingInfo info;
  info.camera = camera;
  info.camera_height = kHeight;
  RecordingWriterOptions options;
  options.image_extension = ".png";
  RecordingWriter writer(dir, info, options);
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i].image = writer.WriteImage(
        frames[i].frame, testing::SampleImage(int(i), camera.width, camera.height));
  writer.Commit(frames, /*has_odometry=*/true, /*has_zones=*/false);
  return dir;
}

// model = s R world + t: an arbitrary frame and scale, as COLMAP gives.
struct ModelFrame {
  double scale = 0.37;
  Eigen::Matrix3d rotation = (Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()))
                                 .toRotationMatrix();
  Eigen::Vector3d translation = Eigen::Vector3d(5, -3, 2);
};

// One COLMAP image of a camera at robot pose `p` with mounting robot_from_camera.
ColmapImage ImageAt(uint32_t id, const std::string& name, const Pose2& p,
                    const Eigen::Matrix3d& robot_from_camera, const ModelFrame& m) {
  const Eigen::Matrix3d world_from_robot =
      Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d centre_in_world(p.x, p.y, kHeight);
  const Eigen::Matrix3d model_from_camera = m.rotation * world_from_robot * robot_from_camera;
  const Eigen::Vector3d centre_in_model = m.scale * (m.rotation * centre_in_world) + m.translation;
  ColmapImage image;
  image.image_id = id;
  image.camera_id = 1;
  image.name = name;
  image.camera_from_world_rotation = Eigen::Quaterniond(model_from_camera.transpose());
  image.camera_from_world_translation = -(model_from_camera.transpose() * centre_in_model);
  return image;
}

ColmapModel PinholeModel(const std::vector<FrameRecord>& frames, const CameraModel& camera,
                         const std::vector<size_t>& skip, const ModelFrame& m = {}) {
  ColmapModel model;
  model.cameras[1] = ColmapCamera{1, "PINHOLE", camera.width, camera.height,
                                  {camera.fx, camera.fy, camera.cx + 0.5, camera.cy + 0.5}};
  for (size_t i = 0; i < frames.size(); ++i) {
    if (std::find(skip.begin(), skip.end(), i) != skip.end()) continue;
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", frames[i].frame);
    model.images[uint32_t(i + 1)] =
        ImageAt(uint32_t(i + 1), name, *frames[i].truth, CameraFromRobotForward().transpose(), m);
  }
  return model;
}

ColmapPosesOptions ImportOptions(const fs::path& model_dir, PoseAlignment align) {
  ColmapPosesOptions options;
  options.model = model_dir;
  options.align = align;
  options.align_threshold = 0.05;
  return options;
}

ProgressOptions Quiet() {
  ProgressOptions p;
  p.quiet = true;
  return p;
}

void ExpectTruthRecovered(const fs::path& out, const std::vector<FrameRecord>& frames,
                          const std::vector<size_t>& skip) {
  const Recording result = ReadRecording(out);
  ASSERT_EQ(result.frames.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const bool skipped = std::find(skip.begin(), skip.end(), i) != skip.end();
    ASSERT_EQ(result.frames[i].truth.has_value(), !skipped) << i;
    if (skipped) continue;
    EXPECT_NEAR(result.frames[i].truth->x, frames[i].truth->x, 1e-6) << i;
    EXPECT_NEAR(result.frames[i].truth->y, frames[i].truth->y, 1e-6) << i;
    EXPECT_NEAR(WrapAngle(result.frames[i].truth->yaw - frames[i].truth->yaw), 0, 1e-6) << i;
    ASSERT_TRUE(result.frames[i].odom.has_value());  // odometry is carried over
  }
}

class ColmapPoses : public TempDirTest {};

TEST_F(ColmapPoses, ImportedModelInAnArbitraryFrameComesBackAsTheTruth) {
  const CameraModel camera = CameraModel::Pinhole(64, 48, 1.5);
  const auto frames = Path(12, /*straight=*/false);
  const fs::path rec = WriteRecording(root_ / "rec", camera, frames);
  const std::vector<size_t> skip = {3, 7};
  WriteColmapModelText(PinholeModel(frames, camera, skip), root_ / "model");
  const auto report = ComputeColmapPoses(rec, root_ / "out",
                                         ImportOptions(root_ / "model", PoseAlignment::kOdometry),
                                         Quiet());
  EXPECT_EQ(report.registered_frames, 10u);
  EXPECT_EQ(report.inliers, 10u);
  EXPECT_NEAR(report.scale, 1 / ModelFrame().scale, 1e-9);
  EXPECT_LT(report.median_residual, 1e-6);
  EXPECT_LT(report.median_tilt_deg, 1e-4);  // acos near 1: ~1e-6 deg from text rounding
  ExpectTruthRecovered(root_ / "out", frames, skip);

  // Quality per frame, and the 3D camera poses at the mounting height.
  const std::string quality = ReadFile(root_ / "out" / "colmap" / "quality.csv");
  EXPECT_NE(quality.find("\n103,0,0,"), std::string::npos) << quality;
  EXPECT_NE(quality.find("\n104,1,1,"), std::string::npos) << quality;
  const auto poses = ReadTum(root_ / "out" / "colmap" / "camera_poses.tum");
  ASSERT_EQ(poses.size(), 10u);
  EXPECT_NEAR(poses[0].position.z(), kHeight, 1e-6);
  EXPECT_NEAR(poses[0].position.x(), frames[0].truth->x, 1e-6);
  const Pose2 ground = GroundPoseFromTum(poses[0], TrajectoryFrame::kCamera,
                                         CameraFromRobotForward().transpose());
  EXPECT_NEAR(WrapAngle(ground.yaw - frames[0].truth->yaw), 0, 1e-6);
  EXPECT_TRUE(fs::exists(root_ / "out" / "colmap" / "poses.json"));
  EXPECT_FALSE(fs::exists(root_ / "out" / "colmap" / "images"));  // work files removed
}

TEST_F(ColmapPoses, AStraightDriveStillLevelsAndAligns) {
  // Centres on a line: a plane through them is undetermined, the cameras' up is not.
  const CameraModel camera = CameraModel::Pinhole(64, 48, 1.5);
  const auto frames = Path(10, /*straight=*/true);
  const fs::path rec = WriteRecording(root_ / "rec", camera, frames);
  WriteColmapModelText(PinholeModel(frames, camera, {}), root_ / "model");
  ComputeColmapPoses(rec, root_ / "out", ImportOptions(root_ / "model", PoseAlignment::kTruth),
                     Quiet());
  ExpectTruthRecovered(root_ / "out", frames, {});
}

TEST_F(ColmapPoses, OutliersAreLeftOutOfTheAlignment) {
  const CameraModel camera = CameraModel::Pinhole(64, 48, 1.5);
  auto frames = Path(14, /*straight=*/false);
  const fs::path model_dir = root_ / "model";
  WriteColmapModelText(PinholeModel(frames, camera, {}), model_dir);
  frames[5].odom->x += 3;  // the odometry jumps at one frame
  const fs::path rec = WriteRecording(root_ / "rec", camera, frames);
  const auto report = ComputeColmapPoses(
      rec, root_ / "out", ImportOptions(model_dir, PoseAlignment::kOdometry), Quiet());
  EXPECT_EQ(report.inliers, 13u);
  EXPECT_NEAR(report.max_residual, 3, 1e-6);
  frames[5].odom->x -= 3;
  ExpectTruthRecovered(root_ / "out", frames, {});
}

TEST_F(ColmapPoses, PanoramaViewsCombineIntoOneRobotPose) {
  const CameraModel camera = CameraModel::Panorama(96, 24, 1.0, 0.1);
  const auto frames = Path(8, /*straight=*/false);
  const fs::path rec = WriteRecording(root_ / "rec", camera, frames);
  ModelFrame m;
  ColmapModel model;
  const CameraModel view = CutViewCamera(camera, ColmapInputOptions().view_fov);
  model.cameras[1] = ColmapCamera{1, "PINHOLE", view.width, view.height,
                                  {view.fx, view.fy, view.cx + 0.5, view.cy + 0.5}};
  uint32_t id = 1;
  for (size_t i = 0; i < frames.size(); ++i)
    for (int v = 0; v < 4; ++v) {
      if (i == 2 && v != 1) continue;  // frame 2: one view registered
      char name[32];
      std::snprintf(name, sizeof name, "%06ld_%d.jpg", frames[i].frame, v);
      model.images[id] = ImageAt(id, name, *frames[i].truth, ViewRotation(kPi / 2 * v, 0.1), m);
      ++id;
    }
  WriteColmapModelText(model, root_ / "model");
  const auto report = ComputeColmapPoses(
      rec, root_ / "out", ImportOptions(root_ / "model", PoseAlignment::kOdometry), Quiet());
  EXPECT_EQ(report.images, 32u);
  EXPECT_EQ(report.registered_images, 29u);
  ExpectTruthRecovered(root_ / "out", frames, {});
  EXPECT_TRUE(fs::exists(root_ / "out" / "colmap" / "camera_poses_view3.tum"));
}

TEST_F(ColmapPoses, RefusesToOverwriteTheInputAndNeedsSomethingToAlignTo) {
  const CameraModel camera = CameraModel::Pinhole(64, 48, 1.5);
  auto frames = Path(6, false);
  const fs::path rec = WriteRecording(root_ / "rec", camera, frames);
  WriteColmapModelText(PinholeModel(frames, camera, {}), root_ / "model");
  EXPECT_THROW(ComputeColmapPoses(rec, rec, ImportOptions(root_ / "model", PoseAlignment::kTruth),
                                  Quiet()),
               UsageError);
  for (auto& f : frames) f.odom.reset();
  RecordingInfo info;
  info.camera = camera;
  RecordingWriter writer(root_ / "no_odometry", info);
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i].image = writer.WriteImage(frames[i].frame, testing::SampleImage(int(i), 64, 48));
  writer.Commit(frames, false, false);
  EXPECT_THROW(ComputeColmapPoses(root_ / "no_odometry", root_ / "out",
                                  ImportOptions(root_ / "model", PoseAlignment::kAuto), Quiet()),
               UsageError);
  EXPECT_FALSE(fs::exists(root_ / "out"));
}

}  // namespace
}  // namespace slowmark
