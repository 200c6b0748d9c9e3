// The whole poses chain with the real `colmap` on real photos: ten KITTI frames (a car's
// forward drive, the case that defeats COLMAP's default initialisation) reconstructed and
// aligned to their GPS/INS truth. Skipped, with a message, when colmap or the data is absent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "core/recording.h"
#include "poses/colmap_poses.h"
#include "poses/colmap_runner.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;

const fs::path kKitti = fs::path(SLOWMARK_SOURCE_DIR) / ".." / "shared" / "data" / "real" / "kitti_seq2";

// KITTI poses.txt rows (camera_to_world, camera z forward, y down) as robot poses on a z-up
// ground: world x = KITTI z, world y = -KITTI x; heading from the camera's forward axis.
std::vector<Pose2> KittiTruth(int frames) {
  std::ifstream in(kKitti / "poses.txt");
  std::vector<Pose2> poses;
  std::string line;
  while (int(poses.size()) < frames && std::getline(in, line)) {
    std::istringstream s(line);
    double m[12];
    for (double& v : m) s >> v;
    const Eigen::Vector3d forward(m[2], m[6], m[10]);  // R's third column
    poses.push_back(Pose2{m[11], -m[3], std::atan2(-forward.x(), forward.z())});
  }
  return poses;
}

class ColmapChain : public testing::TempDirTest {};

TEST_F(ColmapChain, TenKittiFramesRegisterAndAlignToTheirTruth) {
  if (!ColmapVersion()) GTEST_SKIP() << "colmap is not installed (./setup.sh installs it)";
  if (!fs::is_directory(kKitti))
    GTEST_SKIP() << kKitti << " is absent (real test data beside the repository)";
  constexpr int kFrames = 10;
  const std::vector<Pose2> truth = KittiTruth(kFrames);
  ASSERT_EQ(int(truth.size()), kFrames);
  RecordingInfo info;
  info.camera = CameraModel::Pinhole(1241, 376, 1.0);
  info.camera.fx = info.camera.fy = 718.856;
  info.camera.cx = 607.1928;
  info.camera.cy = 185.2157;
  info.camera_height = 1.65;
  RecordingWriter writer(root_ / "kitti", info);
  std::vector<FrameRecord> frames;
  for (int i = 0; i < kFrames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    FrameRecord f;
    f.frame = i;
    f.t = 0.1 * i;
    f.truth = truth[i];
    f.image = writer.AddImageFile(i, kKitti / "image_l" / name, /*link=*/false);
    frames.push_back(f);
  }
  writer.Commit(frames, false, false);

  ColmapPosesOptions options;
  options.align = PoseAlignment::kTruth;
  options.num_threads = 1;  // ctest runs other tests beside it
  ProgressOptions quiet;
  quiet.quiet = true;
  const ColmapPosesReport report =
      ComputeColmapPoses(root_ / "kitti", root_ / "kitti_colmap", options, quiet);
  EXPECT_GE(report.registered_frames, 9u);
  EXPECT_LT(report.median_residual, 0.10);  // m, against GPS/INS over ~10 m of road
  EXPECT_LT(report.median_reprojection_error, 1.0);  // px
  const Recording out = ReadRecording(root_ / "kitti_colmap");
  size_t with_truth = 0;
  for (const FrameRecord& f : out.frames) with_truth += f.truth.has_value();
  EXPECT_EQ(with_truth, report.registered_frames);
  EXPECT_TRUE(fs::exists(root_ / "kitti_colmap" / "colmap" / "colmap.log"));
}

}  // namespace
}  // namespace slowmark
