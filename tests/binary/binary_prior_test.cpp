#include "localize/binary/binary_prior.h"

#include <gtest/gtest.h>

#include "binary_test_util.h"
#include "core/progress.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::binary {
namespace {

BinaryPriorOptions SmallPrior() {
  BinaryPriorOptions o;
  o.gist.width = 128;
  o.gist.height = 32;
  o.gist.boundary_extension = 8;
  o.semantic.bits = 16;
  o.semantic.hidden = {48};
  o.semantic.gaussian_rbm.epochs = 5;
  o.semantic.binary_rbm.epochs = 5;
  o.semantic.fine_tune.epochs = 5;
  o.semantic.gaussian_rbm.batch_size = o.semantic.binary_rbm.batch_size = 20;
  o.semantic.fine_tune.batch_size = 20;
  o.filter.particles = 2000;
  o.warmup_frames = 3;
  o.max_spread = 100;
  o.min_mass = 0;
  return o;
}

class BinaryPriorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    DefaultProgressOptions().quiet = true;
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("slowmark_binary_prior_" + std::to_string(getpid())));
    std::filesystem::remove_all(*dir_);
    std::filesystem::create_directories(*dir_);
    sim::SimulateOptions s;
    s.scene = "small";
    s.trajectory = "random";
    s.frames = 60;
    s.width = 360;
    s.height = 60;
    s.samples = 1;
    s.anchors = false;
    s.random_seed = 3;
    sim::Simulate(s, *dir_ / "rec");
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::filesystem::path* dir_;
};
std::filesystem::path* BinaryPriorTest::dir_ = nullptr;

TEST(BinaryPriorOptions, DefaultsPassCheck) {
  BinaryPriorOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.gist.sectors, 8);
  o.encoder = "pca";
  EXPECT_THROW(o.Check(), UsageError);
}

TEST_F(BinaryPriorTest, TrainSaveLoadIsBitExactAndTrackerRuns) {
  const Recording rec = ReadRecording(*dir_ / "rec");
  BinaryPriorTrainReport report;
  const BinaryPrior prior = BinaryPrior::Train(rec, SmallPrior(), &report);
  EXPECT_EQ(report.frames, 60);
  EXPECT_EQ(report.mapped_frames, 60);
  EXPECT_GT(report.known_cells, 5);
  ASSERT_FALSE(report.semantic.fine_tune_loss.empty());
  EXPECT_EQ(prior.map().bits(), 16);

  prior.Save(*dir_ / "model");
  const BinaryPrior loaded = BinaryPrior::Load(*dir_ / "model");
  EXPECT_EQ(testing::Serialized(loaded.map(), "map"), testing::Serialized(prior.map(), "map"));
  ModelWriter a("x"), b("x");
  prior.encoder().Write(a, "e");
  loaded.encoder().Write(b, "e");
  EXPECT_EQ(a.SerializeArrays(), b.SerializeArrays());
  EXPECT_EQ(loaded.options().filter.particles, 2000);
  EXPECT_EQ(loaded.options().gist.width, 128);

  // The same frames give the same codes and, for a seed, the same estimates.
  BinaryPriorTracker t1(prior, 5), t2(loaded, 5);
  int estimates = 0;
  for (size_t i = 0; i < rec.frames.size(); ++i) {
    const cv::Mat img = rec.LoadImage(i);
    ASSERT_EQ(prior.Encode(img), loaded.Encode(img));
    const auto e1 = t1.Update(img, rec.frames[i].odom);
    const auto e2 = t2.Update(img, rec.frames[i].odom);
    ASSERT_EQ(e1.has_value(), e2.has_value());
    if (!e1) continue;
    ++estimates;
    EXPECT_EQ(e1->position, e2->position);
    EXPECT_TRUE(e1->position.allFinite());
  }
  EXPECT_EQ(estimates, 60 - 2);  // all frames after the warm-up (gates wide open)

  // Without odometry the motion bit drives the filter.
  BinaryPriorTracker t3(prior, 6);
  for (size_t i = 0; i < 10; ++i) t3.Update(rec.LoadImage(i), std::nullopt);
  EXPECT_EQ(t3.frames(), 10);
  EXPECT_THROW(BinaryPrior::Load(*dir_ / "missing"), Error);
}

TEST_F(BinaryPriorTest, LshPriorRoundTrip) {
  const Recording rec = ReadRecording(*dir_ / "rec");
  BinaryPriorOptions o = SmallPrior();
  o.encoder = "lsh";
  o.lsh.bits_per_table = 8;
  o.lsh.tables = 3;
  const BinaryPrior prior = BinaryPrior::Train(rec, o);
  EXPECT_EQ(prior.map().bits(), 24);
  prior.Save(*dir_ / "lsh");
  const BinaryPrior loaded = BinaryPrior::Load(*dir_ / "lsh");
  EXPECT_EQ(loaded.encoder().kind(), "lsh");
  EXPECT_EQ(testing::Serialized(loaded.map(), "map"), testing::Serialized(prior.map(), "map"));
  const cv::Mat img = rec.LoadImage(7);
  EXPECT_EQ(loaded.Encode(img), prior.Encode(img));
}

}  // namespace
}  // namespace slowmark::binary
