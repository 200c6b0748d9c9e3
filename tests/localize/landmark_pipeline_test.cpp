// Landmark-SFA mapping on synthetic recordings: errors that must leave no model folder behind
// (a landmark whose detector never fires in the mapping recording), and map's weak verdicts.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "core/progress.h"
#include "landmarks/detector.h"
#include "landmarks/landmark_spec.h"
#include "localize/localization_model.h"
#include "localize/pipeline.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"
#include "tests/localize/small_network.h"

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
  DefaultProgressOptions().quiet = true;
  d.threads = 2;
  d.mining.frames = 20;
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

// map's verdict per landmark (issue 22 §2): a landmark whose validation median is above
// max_weak_ratio of the constant guess's is `weak` and dropped; map fails only when nothing is
// left, and --keep-weak keeps it, marked weak in model.json.
TEST_F(LandmarkPipelineTest, AWeakLandmarkIsDroppedUnlessKeepWeak) {
  DefaultProgressOptions().quiet = true;
  testing::SyntheticScene scene;
  scene.frames = 60;
  const Recording mapping = testing::MakeSyntheticRecording(root_ / "mapping", scene, true, 1, /*truth=*/true);
  DetectorOptions d;
  DefaultProgressOptions().quiet = true;
  d.threads = 2;
  d.mining.frames = 20;
  d.anchor_boards.hide = false;
  TrainDetector(mapping, testing::SyntheticLabels(scene), {}, d).Save(root_ / "detector");
  LandmarkSpec spec;
  spec.id = 0;
  spec.name = "target";
  spec.anchor = 4;
  WriteLandmarks(root_ / "landmarks.json", {spec});

  // A small network on 40 x 40 views, one top layer and no normalization: one network to train.
  MapOptions mo;
  testing::UseSmallNetwork(&mo.landmark);

  // No estimate can be within a millionth of the constant guess's error: weak.
  mo.max_weak_ratio = 1e-6;
  try {
    MapLandmarkSfa(mapping, root_ / "landmarks.json", root_ / "detector", mo, root_ / "model");
    FAIL() << "mapping with its one landmark weak must fail";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nothing to map"), std::string::npos) << m;
    EXPECT_NE(m.find("--keep-weak"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(root_ / "model"));

  mo.keep_weak = true;
  const MapReport kept = MapLandmarkSfa(mapping, root_ / "landmarks.json", root_ / "detector", mo, root_ / "model");
  ASSERT_EQ(kept.manifest.estimators.size(), 1u);
  const ModelManifest read = ReadManifest(root_ / "model");
  ASSERT_EQ(read.estimators.size(), 1u);
  EXPECT_EQ(read.estimators[0].verdict.level, Verdict::Level::kWeak);
  EXPECT_NE(read.estimators[0].verdict.reason.find("cannot help the fusion"), std::string::npos);
  ASSERT_EQ(kept.verdicts.size(), 1u);
  EXPECT_EQ(kept.verdicts[0].find("(dropped)"), std::string::npos) << kept.verdicts[0];

  // Below the ratio the same landmark is ok.
  mo.keep_weak = false;
  mo.overwrite = true;
  mo.max_weak_ratio = 1e6;
  const MapReport ok = MapLandmarkSfa(mapping, root_ / "landmarks.json", root_ / "detector", mo, root_ / "model");
  ASSERT_EQ(ok.manifest.estimators.size(), 1u);
  EXPECT_EQ(ReadManifest(root_ / "model").estimators[0].verdict.level, Verdict::Level::kOk);
}

}  // namespace
}  // namespace slowmark
