// The Fourier-SFA pipeline end to end on simulated recordings: map, localize, evaluate,
// report; and the errors that must leave no model folder behind.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "localize/evaluation.h"
#include "localize/localizer.h"
#include "localize/pipeline.h"
#include "localize/report.h"
#include "tests/core/test_dir.h"
#include "tools/simgarden/simulate.h"

namespace slowmark {
namespace {

class FourierPipelineTest : public testing::TempDirTest {
 protected:
  Recording Simulate(const std::string& name, const std::string& trajectory, int frames, int width = 360) {
    sim::SimulateOptions o;
    o.scene = "small";
    o.trajectory = trajectory;
    o.frames = frames;
    o.width = width;
    o.height = width / 6;
    o.samples = 1;
    o.random_seed = 4;
    o.anchors = false;
    DefaultProgressOptions().quiet = true;
    sim::Simulate(o, root_ / name);
    return ReadRecording(root_ / name);
  }
};

TEST_F(FourierPipelineTest, LocalizesBetterThanTheGardenCentre) {
  const Recording mapping = Simulate("map", "random", 900);
  const Recording test = Simulate("test", "grid", 80);
  MapOptions mo;
  mo.method = "fourier-sfa";
  const MapReport r = MapFourierSfa(mapping, mo, root_ / "model");
  ASSERT_EQ(r.manifest.estimators.size(), 1u);
  EXPECT_GT(r.manifest.estimators[0].report.validation_samples, 50);
  std::printf("validation median %.2f m (train %.2f m)\n", r.manifest.estimators[0].report.validation_median,
              r.manifest.estimators[0].report.train_median);
  {
    const Metrics self = Evaluate(mapping, Localize(mapping, root_ / "model"));
    std::printf("on the mapping recording: median %.2f m\n", self.Find("fourier-sfa")->median);
  }
  const std::vector<Estimate> est = Localize(test, root_ / "model");
  ASSERT_EQ(est.size(), test.frames.size());
  const Metrics m = Evaluate(test, est);
  const EstimatorMetrics* f = m.Find("fourier-sfa");
  ASSERT_NE(f, nullptr);
  // Baseline: always predicting the centre of the 11 x 8 m lawn.
  std::vector<double> centre;
  for (const auto& fr : test.frames) centre.push_back(std::hypot(fr.truth->x - 5.5, fr.truth->y - 4.0));
  const double diagonal = std::hypot(11.0, 8.0);
  std::printf("fourier-sfa median %.2f m, centre median %.2f m\n", f->median, Percentile(centre, 0.5));
  EXPECT_LT(f->median, 0.25 * diagonal);
  EXPECT_LT(f->median, Percentile(centre, 0.5));
  const auto files = WriteReport(test, est, root_ / "report");
  for (const auto& p : files) EXPECT_TRUE(std::filesystem::exists(p)) << p;
}

TEST_F(FourierPipelineTest, MappingWithoutTruthFailsAndLeavesNoModel) {
  Recording mapping = Simulate("map", "random", 40);
  mapping.frames[7].truth.reset();
  MapOptions mo;
  mo.method = "fourier-sfa";
  try {
    MapFourierSfa(mapping, mo, root_ / "model");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv"), std::string::npos) << e.what();
  }
  for (const auto& name : Entries()) EXPECT_EQ(name.find("model"), std::string::npos) << name;
}

TEST_F(FourierPipelineTest, ModelForAnotherCameraOrDamagedIsRejected) {
  const Recording mapping = Simulate("map", "random", 200);
  MapOptions mo;
  mo.method = "fourier-sfa";
  MapFourierSfa(mapping, mo, root_ / "model");
  const Recording other = Simulate("other", "grid", 4, 480);
  try {
    Localize(other, root_ / "model");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'camera'"), std::string::npos) << e.what();
  }
  // Flip one byte of an estimator file: the checksum catches it.
  const auto arrays = root_ / "model" / "fourier-sfa" / "arrays.bin";
  std::string bytes = testing::ReadText(arrays);
  bytes[bytes.size() / 2] ^= 1;
  testing::WriteText(arrays, bytes);
  try {
    Localize(mapping, root_ / "model");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slowmark
