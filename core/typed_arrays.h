// Typed-array files: the binary part of every model folder (docs/design.md §4; docs/sfa.md
// "arrays.bin"): the SFA models' and the binary prior's arrays.bin, the detector's weights.bin
// and the view streams' landmark_<id>.bin.
//
// Why here: the sfa, landmarks and binary layers all store arrays in this one format, so it
// lives in core and none of them depends on another for it.
//
// Layout (all integers unsigned, in the byte order of the endianness tag):
//   file header : char[8] "SMKARRAY", u32 version (1 or 2), u32 endianness tag 0x01020304,
//                 u64 array count
//   version 1, per array (float64 matrices): u32 name length (1..255), name bytes (UTF-8),
//                 char[4] scalar type "f64\0", u64 rows, u64 cols, rows*cols IEEE-754 float64
//                 values in row-major order
//   version 2, per array (typed): u32 name length (1..255), name bytes, char[4] scalar type
//                 ("f64\0", "f32\0", "u8\0\0" or "i64\0"), u32 rank (1..4), rank × u64 dims,
//                 then the values in row-major order (IEEE-754, bytes, or two's-complement int64)
//
// Contract of the readers: every size is checked against the bytes that remain before anything
// is allocated; NaN and infinite f64 / f32 values are refused (model values are finite); array
// names are unique; no byte may follow the last array; every error is a slowmark::Error that
// names the file (`where`) and the array. ParseTypedArrays reads both versions (a version 1
// matrix is an f64 array of rank 2), and ParseMatrices reads version 2 files whose arrays are
// all f64 of rank 1 or 2: one reader for both versions. A round trip is bit-exact: values are
// stored as raw IEEE-754 bits.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace slowmark {

inline constexpr std::uint32_t kMatrixArraysVersion = 1;  // float64 matrices (SerializeMatrices)
inline constexpr std::uint32_t kTypedArraysVersion = 2;   // typed arrays (TypedArrayWriter)

struct TypedArray {
  std::string type;                  // "f64", "f32", "u8" or "i64"
  std::vector<std::uint64_t> shape;  // 1..4 dims
  std::string bytes;                 // raw values, row-major
  std::uint64_t Count() const;       // product of shape
  std::vector<float> F32() const;    // values (type must be f32)
  std::vector<std::int64_t> I64() const;  // values (type must be i64)
};

// Collects typed arrays in insertion order and serializes them (version 2).
class TypedArrayWriter {
 public:
  void PutF32(const std::string& name, const std::vector<float>& values, const std::vector<std::uint64_t>& shape);
  void PutU8(const std::string& name, const std::string& bytes, const std::vector<std::uint64_t>& shape);
  void PutI64(const std::string& name, const std::vector<std::int64_t>& values, const std::vector<std::uint64_t>& shape);
  std::string Serialize() const;

 private:
  void Put(const std::string& name, TypedArray array);  // InternalError on a duplicate or bad shape
  std::vector<std::pair<std::string, TypedArray>> arrays_;
};

// Parses array file bytes of version 1 or 2; `where` (the file name) is named in errors.
std::map<std::string, TypedArray> ParseTypedArrays(const std::string& bytes, const std::string& where);
// The named array of the expected type and shape (a dim < 0 matches any size); throws Error.
const TypedArray& RequireArray(const std::map<std::string, TypedArray>& arrays, const std::string& name,
                               const std::string& type, const std::vector<long>& shape, const std::string& where);

// Float64 matrices, in name order, as a version 1 file. Names must be 1..255 bytes
// (InternalError otherwise).
std::string SerializeMatrices(const std::map<std::string, Eigen::MatrixXd>& matrices);
// Parses a file of float64 matrices (version 1, or version 2 with f64 arrays of rank 1 or 2; a
// rank-1 array is a column); throws Error naming `where` and the array.
std::map<std::string, Eigen::MatrixXd> ParseMatrices(const std::string& bytes, const std::string& where);
// Is `name` a valid array name (1..255 bytes)?
bool IsArrayName(const std::string& name);

}  // namespace slowmark
