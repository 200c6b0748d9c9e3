#include "localize/binary/encoder_factory.h"
#include "localize/binary/rbm.h"

#include <gtest/gtest.h>

#include <random>

#include "binary_test_util.h"
#include "localize/binary/lsh.h"

namespace slowmark::binary {
namespace {

// Descriptors from a few clusters in a low-dimensional subspace plus noise (like GIST of a
// garden: few places, strongly correlated dimensions).
Eigen::MatrixXd ClusteredData(int n, int dim, int clusters, uint64_t seed,
                              std::vector<int>* labels = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd centres(clusters, dim);
  for (long i = 0; i < centres.size(); ++i) centres.data()[i] = 2 * normal(rng);
  Eigen::MatrixXd x(n, dim);
  for (int i = 0; i < n; ++i) {
    const int c = i % clusters;
    if (labels) labels->push_back(c);
    for (int d = 0; d < dim; ++d) x(i, d) = 5 + centres(c, d) + 0.3 * normal(rng);
  }
  return x;
}

TEST(Rbm, DefaultsPassCheck) {
  EXPECT_NO_THROW(RbmOptions{}.Check());
  EXPECT_NO_THROW(FineTuneOptions{}.Check());
  EXPECT_NO_THROW(SemanticHashingOptions{}.Check());
  EXPECT_NO_THROW(LshOptions{}.Check());
  SemanticHashingOptions o;
  o.bits = 4;
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(Rbm, GaussianRbmReconstructionErrorDecreases) {
  Eigen::MatrixXd x = ClusteredData(600, 40, 6, 1);
  x = (x.rowwise() - x.colwise().mean());
  x.array().rowwise() /= (x.array().square().colwise().mean().sqrt());
  RbmOptions o;
  o.learning_rate = 0.005;
  o.epochs = 20;
  std::vector<double> errors;
  TrainRbm(x, 30, true, o, &errors);
  ASSERT_EQ(errors.size(), 21u);
  EXPECT_LT(errors.back(), 0.5 * errors.front());
  EXPECT_LT(errors[20], errors[2]);  // keeps improving after the first epochs
}

TEST(Rbm, BinaryRbmReconstructionErrorDecreases) {
  std::mt19937_64 rng(2);
  Eigen::MatrixXd x(500, 30);
  for (int i = 0; i < 500; ++i)
    for (int d = 0; d < 30; ++d) x(i, d) = ((i % 5) * 7 + d) % 3 == 0 ? 0.9 : 0.1;
  std::vector<double> errors;
  RbmOptions o;
  o.epochs = 15;
  TrainRbm(x, 10, false, o, &errors);
  EXPECT_LT(errors.back(), 0.5 * errors.front());
}

SemanticHashingOptions SmallDbn() {
  SemanticHashingOptions o;
  o.bits = 16;
  o.hidden = {32};
  o.gaussian_rbm.epochs = 15;
  o.binary_rbm.epochs = 15;
  o.fine_tune.epochs = 15;
  return o;
}

TEST(SemanticHashing, FineTuningReducesReconstructionErrorAndCodesAreBalanced) {
  std::vector<int> labels;
  const Eigen::MatrixXd x = ClusteredData(800, 48, 8, 3, &labels);
  SemanticHashingReport report;
  const SemanticHasher h = SemanticHasher::Train(x, SmallDbn(), &report);
  ASSERT_EQ(report.pretrain_errors.size(), 2u);
  for (const auto& e : report.pretrain_errors) EXPECT_LT(e.back(), e.front());
  ASSERT_EQ(report.fine_tune_loss.size(), 16u);
  EXPECT_LT(report.fine_tune_loss.back(), report.fine_tune_loss.front());
  const std::vector<Code> codes = h.EncodeRows(x);
  // Median thresholds: every bit is 1 for about half of the training set.
  for (int b = 0; b < 16; ++b) {
    int ones = 0;
    for (Code c : codes) ones += int((c >> b) & 1);
    EXPECT_NEAR(ones / 800.0, 0.5, 0.15) << "bit " << b;
  }
  // Similar descriptors get similar codes: same cluster nearer than other clusters.
  double same = 0, other = 0;
  int ns = 0, no = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = i + 1; j < 200; ++j) {
      const int d = HammingDistance(codes[size_t(i)], codes[size_t(j)]);
      if (labels[size_t(i)] == labels[size_t(j)]) same += d, ++ns;
      else other += d, ++no;
    }
  EXPECT_LT(same / ns, 0.5 * (other / no));
}

TEST(SemanticHashing, SaveLoadRoundTripIsBitExact) {
  const Eigen::MatrixXd x = ClusteredData(300, 24, 5, 4);
  SemanticHashingOptions o = SmallDbn();
  o.gaussian_rbm.epochs = o.binary_rbm.epochs = o.fine_tune.epochs = 3;
  const SemanticHasher h = SemanticHasher::Train(x, o);
  const auto dir = testing::TestDir("dbn");
  ModelWriter w("dbn");
  h.Write(w, "encoder");
  w.Save(dir / "m");
  const ModelReader r = ModelReader::Load(dir / "m");
  const auto loaded = ReadEncoder(r, "encoder");
  ASSERT_EQ(loaded->kind(), "semantic");
  const auto& lh = dynamic_cast<const SemanticHasher&>(*loaded);
  EXPECT_EQ(testing::Serialized(lh, "encoder"), testing::Serialized(h, "encoder"));
  EXPECT_EQ(loaded->EncodeRows(x), h.EncodeRows(x));
  EXPECT_EQ(lh.CodeActivations(x), h.CodeActivations(x));
  std::filesystem::remove_all(dir);
}

TEST(Lsh, BalancedBitsAndRoundTrip) {
  const Eigen::MatrixXd x = ClusteredData(400, 24, 7, 5);
  LshOptions o;
  o.bits_per_table = 6;
  o.tables = 5;
  const LshHasher h = LshHasher::Train(x, o);
  EXPECT_EQ(h.bits(), 30);
  const auto codes = h.EncodeRows(x);
  for (int b = 0; b < 30; ++b) {
    int ones = 0;
    for (Code c : codes) ones += int((c >> b) & 1);
    EXPECT_NEAR(ones / 400.0, 0.5, 0.2);
  }
  const auto dir = testing::TestDir("lsh");
  ModelWriter w("lsh");
  h.Write(w, "encoder");
  w.Save(dir / "m");
  const auto loaded = ReadEncoder(ModelReader::Load(dir / "m"), "encoder");
  EXPECT_EQ(testing::Serialized(dynamic_cast<const LshHasher&>(*loaded), "encoder"),
            testing::Serialized(h, "encoder"));
  EXPECT_EQ(loaded->EncodeRows(x), codes);
  o.tables = 20;
  EXPECT_THROW(o.Check(), UsageError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace slowmark::binary
