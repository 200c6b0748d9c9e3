#include "core/typed_arrays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "core/model_folder.h"

namespace slowmark {
namespace {

TEST(TypedArrays, HugeShapeIsRejectedBeforeAllocating) {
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
TEST(TypedArrays, EmptyArrayWithAHugeDimensionLoadsAtOnce) {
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
TEST(TypedArrays, NonFiniteValuesAreRejected) {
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

TEST(TypedArrays, WrongEndiannessIsRejected) {
  ModelWriter writer("x");
  writer.Put("a", Eigen::MatrixXd::Ones(1, 1));
  std::string bytes = writer.SerializeArrays();
  std::swap(bytes[12], bytes[15]);
  std::swap(bytes[13], bytes[14]);
  EXPECT_THROW(ModelReader::ParseArrays(bytes, "test.bin"), Error);
}

// The detector's and the view streams' arrays (version 2).
TEST(TypedArrays, RoundTripAndTruncation) {
  TypedArrayWriter w;
  w.PutF32("a", {1.5f, -2.f, 3.f, 4.f}, {2, 2});
  w.PutU8("b", std::string("\x01\x02\x03", 3), {3});
  w.PutI64("c", {-7, 1LL << 40}, {2});
  const std::string bytes = w.Serialize();
  const auto arrays = ParseTypedArrays(bytes, "x.bin");
  EXPECT_EQ(RequireArray(arrays, "a", "f32", {2, 2}, "x.bin").F32()[1], -2.f);
  EXPECT_EQ(RequireArray(arrays, "c", "i64", {-1}, "x.bin").I64()[1], 1LL << 40);
  EXPECT_EQ(RequireArray(arrays, "b", "u8", {3}, "x.bin").bytes, std::string("\x01\x02\x03", 3));
  EXPECT_THROW(RequireArray(arrays, "a", "f32", {4}, "x.bin"), Error);
  EXPECT_THROW(RequireArray(arrays, "a", "i64", {2, 2}, "x.bin"), Error);
  for (size_t cut : {size_t(3), size_t(30), bytes.size() - 1}) {
    try {
      ParseTypedArrays(bytes.substr(0, cut), "x.bin");
      FAIL() << "no error at " << cut;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("x.bin"), std::string::npos);
    }
  }
  std::string huge = bytes;
  huge[37 + 5] = char(0x01);  // first dim of "a" (at byte 37) becomes 2^40 + 2
  EXPECT_THROW(ParseTypedArrays(huge, "x.bin"), Error);
  // Not float64 matrices: the sfa model reader refuses them with the array's name.
  try {
    ModelReader::ParseArrays(bytes, "x.bin");
    FAIL() << "typed arrays read as matrices";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
}

// One reader for both versions: an sfa (version 1) file reads as f64 arrays of rank 2.
TEST(TypedArrays, ReadsVersionOneMatrixFiles) {
  ModelWriter w("x");
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  w.Put("m", m);
  const auto arrays = ParseTypedArrays(w.SerializeArrays(), "y.bin");
  const TypedArray& a = RequireArray(arrays, "m", "f64", {2, 3}, "y.bin");
  double v[6];
  std::memcpy(v, a.bytes.data(), sizeof(v));
  EXPECT_EQ(v[1], 2.0);
  EXPECT_EQ(v[3], 4.0);
  EXPECT_EQ(ModelReader::ParseArrays(w.SerializeArrays(), "y.bin").at("m"), m);
}

}  // namespace
}  // namespace slowmark
