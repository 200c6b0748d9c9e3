// Landmark-SFA mapping errors that must leave no model folder behind (issue 5, "Tests"): a
// landmark whose detector never fires in the mapping recording.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "core/progress.h"
#include "landmarks/detector.h"
#include "landmarks/landmark_spec.h"
#include "localize/pipeline.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

class LandmarkPipelineTest : public testing::TempDirTest {};

// Clutter only (the landmark is never in view), with truth poses, on the synthetic camera.
Recording ClutterRecording(const std::filesystem::path& dir, const testing::SyntheticScene& s, int frames) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(s.width, s.height, 0.5);
  RecordingWriterOptions wo;
  wo.image_extension = ".png";
  RecordingWriter writer(dir, info, wo);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> ux(0, s.width - 1), uy(0, s.height - 1), us(3, 14), uc(40, 220);
  std::vector<FrameRecord> records;
  for (int k = 0; k < frames; ++k) {
    cv::Mat image(s.height, s.width, CV_8UC3, cv::Scalar(90, 130, 100));
    for (int n = 0; n < 120; ++n)
      cv::rectangle(image, cv::Rect(ux(rng), uy(rng), us(rng), us(rng)), cv::Scalar(uc(rng), uc(rng), uc(rng)), cv::FILLED);
    FrameRecord f;
    f.frame = k;
    f.t = 0.2 * k;
    f.image = writer.WriteImage(f.frame, image);
    f.truth = Pose2{0.05 * k, 1.0, 0.0};
    records.push_back(f);
  }
  writer.Commit(records, false, false);
  return ReadRecording(dir);
}

TEST_F(LandmarkPipelineTest, LandmarkNeverDetectedFailsAndLeavesNoModel) {
  DefaultProgressOptions().quiet = true;
  testing::SyntheticScene scene;
  scene.frames = 40;
  const Recording train = testing::MakeSyntheticRecording(root_ / "train", scene, true, 1);
  DetectorOptions d;
  d.quiet = true;
  d.threads = 2;
  d.mining_frames = 20;
  TrainDetector(train, testing::SyntheticLabels(scene), {}, d).Save(root_ / "detector");
  LandmarkSpec spec;
  spec.id = 0;
  spec.name = "target";
  spec.anchor = 4;
  WriteLandmarks(root_ / "landmarks.json", {spec});
  const Recording mapping = ClutterRecording(root_ / "mapping", scene, 60);
  MapOptions mo;
  try {
    MapLandmarkSfa(mapping, root_ / "landmarks.json", root_ / "detector", mo, root_ / "model");
    FAIL() << "mapping a landmark that is never detected must fail";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("landmarks.json"), std::string::npos) << m;
    EXPECT_NE(m.find("landmark 0"), std::string::npos) << m;
    EXPECT_NE(m.find("detected in"), std::string::npos) << m;
  }
  for (const auto& name : Entries()) EXPECT_EQ(name.find("model"), std::string::npos) << name;
  // --drop-undetected skips it; with no landmark left, mapping still fails and writes nothing.
  mo.drop_undetected = true;
  try {
    MapLandmarkSfa(mapping, root_ / "landmarks.json", root_ / "detector", mo, root_ / "model");
    FAIL() << "mapping with every landmark dropped must fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to map"), std::string::npos) << e.what();
  }
  for (const auto& name : Entries()) EXPECT_EQ(name.find("model"), std::string::npos) << name;
}

}  // namespace
}  // namespace slowmark
