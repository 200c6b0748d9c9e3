#include "sfa/model_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "sfa/hierarchy.h"
#include "sfa/regression.h"
#include "sfa/sfa_node.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::TempFolder;

bool BitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * size_t(a.size())) == 0;
}

RowMatrix Signals(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  RowMatrix x(n, dim);
  for (int t = 0; t < n; ++t)
    for (int j = 0; j < dim; ++j) x(t, j) = std::sin(0.01 * (j + 1) * t + j) + 0.1 * normal(rng);
  return x;
}

TEST(ModelIo, LinearSfaRoundTripIsBitExact) {
  TempFolder dir("linear");
  const RowMatrix x = Signals(300, 4, 1);
  const LinearSfa sfa = FitLinearSfa({x}, {});
  sfa.Save(dir.path() / "m");
  const LinearSfa back = LinearSfa::Load(dir.path() / "m");
  EXPECT_TRUE(BitEqual(sfa.weights(), back.weights()));
  EXPECT_TRUE(BitEqual(sfa.mean(), back.mean()));
  EXPECT_TRUE(BitEqual(sfa.delta(), back.delta()));
  EXPECT_TRUE(BitEqual(sfa.Apply(x), back.Apply(x)));
}

TEST(ModelIo, SfaNodeRoundTripIsBitExact) {
  TempFolder dir("node");
  const RowMatrix x = Signals(300, 5, 2);
  SfaNodeOptions options;
  options.reduce_dim = 3;
  options.output_dim = 4;
  options.clip = 3.0;
  const SfaNode node = FitSfaNode({x}, options);
  node.Save(dir.path() / "m");
  const SfaNode back = SfaNode::Load(dir.path() / "m");
  EXPECT_EQ(back.clip(), 3.0);
  EXPECT_TRUE(BitEqual(node.Apply(x), back.Apply(x)));
  EXPECT_TRUE(BitEqual(node.slow().weights(), back.slow().weights()));
  EXPECT_TRUE(BitEqual(node.reduce().weights(), back.reduce().weights()));
}

TEST(ModelIo, RegressorRoundTripIsBitExact) {
  TempFolder dir("regressor");
  const RowMatrix f = Signals(200, 3, 3);
  RowMatrix y(200, 2);
  y.col(0) = f.col(0) + f.col(1).cwiseProduct(f.col(2));
  y.col(1) = f.col(2);
  const RidgeRegressor model = FitRidge(f, y, 3, 2, 1e-4);
  model.Save(dir.path() / "m");
  const RidgeRegressor back = RidgeRegressor::Load(dir.path() / "m");
  EXPECT_EQ(back.lambda(), 1e-4);
  EXPECT_TRUE(BitEqual(model.Predict(f), back.Predict(f)));
}

TEST(ModelIo, HierarchyRoundTripIsBitExact) {
  TempFolder dir("hierarchy");
  test::WallViewOptions wall;
  wall.size = 16;
  const test::WallScene scene(wall);
  const auto walk = scene.Walk(120, 3);
  HierarchyOptions options;
  options.input_width = options.input_height = 16;
  options.layers.resize(2);
  options.layers[0].field_size = 8;
  options.layers[0].stride = 4;
  options.layers[0].node.reduce_dim = 6;
  options.layers[0].node.output_dim = 6;
  options.layers[1].field_size = 3;
  options.layers[1].stride = 1;
  options.layers[1].node.reduce_dim = 8;
  options.layers[1].node.output_dim = 4;
  options.quiet = true;
  const HierarchicalNetwork net = TrainHierarchy(InMemoryViews({walk.views}), options);
  net.Save(dir.path() / "m");
  const HierarchicalNetwork back = HierarchicalNetwork::Load(dir.path() / "m");
  EXPECT_EQ(back.num_layers(), 2);
  EXPECT_TRUE(BitEqual(net.Execute(walk.views), back.Execute(walk.views)));
}

class CorruptModel : public ::testing::Test {
 protected:
  void SetUp() override {
    LinearSfa(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Identity(3, 2), Eigen::VectorXd::Ones(2), 0).Save(model_);
  }
  std::string ErrorOf() {
    try {
      LinearSfa::Load(model_);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  TempFolder dir_{"corrupt"};
  std::filesystem::path model_ = dir_.path() / "m";
};

TEST_F(CorruptModel, TruncatedArraysAreRejected) {
  const std::string bytes = ReadFile(model_ / "arrays.bin");
  WriteFileAtomic(model_ / "arrays.bin", bytes.substr(0, bytes.size() - 8));
  EXPECT_NE(ErrorOf().find("differs from the manifest"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, ChecksumMismatchIsRejected) {
  std::string bytes = ReadFile(model_ / "arrays.bin");
  bytes[bytes.size() - 3] ^= 0x55;
  WriteFileAtomic(model_ / "arrays.bin", bytes);
  EXPECT_NE(ErrorOf().find("checksum"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, OtherVersionIsRejected) {
  auto manifest = nlohmann::json::parse(ReadFile(model_ / "model.json"));
  manifest["format_version"] = 99;
  WriteFileAtomic(model_ / "model.json", manifest.dump());
  EXPECT_NE(ErrorOf().find("version 99"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, EditedManifestIsRejected) {
  auto manifest = nlohmann::json::parse(ReadFile(model_ / "model.json"));
  manifest["meta"]["edited"] = true;
  WriteFileAtomic(model_ / "model.json", manifest.dump(2));
  EXPECT_NE(ErrorOf().find("manifest_fnv1a64"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, WrongTypeIsRejected) {
  EXPECT_THROW(SfaNode::Load(model_), Error);
  EXPECT_EQ(PeekModelType(model_), "linear_sfa");
}

TEST(ModelIo, HugeShapeIsRejectedBeforeAllocating) {
  ModelWriter writer("x");
  writer.Put("a", Eigen::MatrixXd::Ones(2, 2));
  std::string bytes = writer.SerializeArrays();
  // Header: 8 magic + 4 version + 4 tag + 8 count; entry: 4 name length + 1 name + 4 type, then rows.
  const size_t rows_at = 24 + 4 + 1 + 4;
  const std::uint64_t huge = 1ull << 40;
  std::memcpy(&bytes[rows_at], &huge, 8);
  try {
    ModelReader::ParseArrays(bytes, "test.bin");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

// Found by fuzzing (tests/fuzz/crashes/typed_arrays): an empty array may have a huge other
// dimension (0 x 2^59 holds no bytes); converting it looped over that dimension for hours.
TEST(ModelIo, EmptyArrayWithAHugeDimensionLoadsAtOnce) {
  ModelWriter writer("x");
  writer.Put("a", Eigen::MatrixXd(0, 2));
  std::string bytes = writer.SerializeArrays();
  const size_t cols_at = 24 + 4 + 1 + 4 + 8;  // as above, then rows (0), then cols
  const std::uint64_t huge = 1ull << 59;  // within the reader's bound (2^63 - 1) / 8
  std::memcpy(&bytes[cols_at], &huge, 8);
  const auto arrays = ModelReader::ParseArrays(bytes, "test.bin");
  ASSERT_EQ(arrays.count("a"), 1u);
  EXPECT_EQ(arrays.at("a").rows(), 0);
  EXPECT_EQ(std::uint64_t(arrays.at("a").cols()), huge);
}

// Issue 24 §4: model values are finite; NaN or inf in a matrix is refused at load.
TEST(ModelIo, NonFiniteValuesAreRejected) {
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    ModelWriter writer("x");
    Eigen::MatrixXd m = Eigen::MatrixXd::Ones(2, 2);
    m(1, 0) = bad;
    writer.Put("w", m);
    try {
      ModelReader::ParseArrays(writer.SerializeArrays(), "test.bin");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("test.bin: array 'w': value #2 is "), std::string::npos) << e.what();
    }
  }
  TypedArrayWriter typed;
  typed.PutF32("f", {1.0f, std::numeric_limits<float>::quiet_NaN()}, {2});
  EXPECT_THROW(ParseTypedArrays(typed.Serialize(), "typed.bin"), Error);
}

TEST_F(CorruptModel, IntegersAreReadExactly) {
  ModelWriter writer("x");
  writer.meta()["n"] = 0.5;
  writer.meta()["big"] = 4294967296LL;
  writer.meta()["seed"] = -1;
  writer.Put("a", Eigen::MatrixXd::Ones(1, 1));
  writer.Save(dir_.path() / "ints");
  const ModelReader reader = ModelReader::Load(dir_.path() / "ints");
  const auto error_of = [&](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of([&] { reader.Meta<int>(reader.meta(), "n"); }).find("field 'n': must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { reader.Meta<int>(reader.meta(), "big"); }).find("field 'big': must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { reader.Meta<std::uint64_t>(reader.meta(), "seed"); }).find("field 'seed'"),
            std::string::npos);
  EXPECT_EQ(reader.Meta<long>(reader.meta(), "big"), 4294967296L);
}

TEST(ModelIo, WrongEndiannessIsRejected) {
  ModelWriter writer("x");
  writer.Put("a", Eigen::MatrixXd::Ones(1, 1));
  std::string bytes = writer.SerializeArrays();
  std::swap(bytes[12], bytes[15]);
  std::swap(bytes[13], bytes[14]);
  EXPECT_THROW(ModelReader::ParseArrays(bytes, "test.bin"), Error);
}

}  // namespace
}  // namespace slowmark::sfa
