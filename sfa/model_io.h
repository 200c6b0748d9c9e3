// Model files of the sfa layer (docs/design.md §4): a model folder holding
//   model.json  — the manifest: format name and version, the object type, the object's
//                 metadata (options, shapes, Δ-values, errors), and the byte size and FNV-1a-64
//                 checksum of arrays.bin;
//   arrays.bin  — every float64 matrix of the object, each preceded by a header that states
//                 its name, scalar type and shape; the file header states the endianness.
//
// arrays.bin layout (all integers unsigned, in the byte order of the endianness tag):
//   file header : char[8] "SMKARRAY", u32 version (=1), u32 endianness tag 0x01020304,
//                 u64 array count
//   per array   : u32 name length (1..255), name bytes (UTF-8), char[4] scalar type "f64\0",
//                 u64 rows, u64 cols, rows*cols IEEE-754 float64 values in row-major order
// A reader checks every size against the bytes that remain in the file before allocating,
// verifies the checksum and the format version, refuses NaN and infinite f64 / f32 values, and
// names the file and array in every error.
// Saving is atomic (AtomicDirectory): an interrupted save never leaves a half-written model.
// A round trip is bit-exact: values are stored as raw IEEE-754 bits.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/checksum.h"
#include "core/error.h"
#include "core/json_read.h"

namespace slowmark::sfa {

// Version 2 (2026-12-21): the manifest is sealed with its own checksum (core/checksum.h) and
// the checksums use the standard FNV-1a offset basis. Version 1 models are refused: fit again.
inline constexpr int kModelFormatVersion = 2;
inline constexpr const char* kModelFormatName = "slowmark-sfa-model";

// Collects an object's metadata and matrices, then writes the model folder.
class ModelWriter {
 public:
  explicit ModelWriter(std::string type);
  nlohmann::json& meta() { return meta_; }
  // Stores a matrix under a unique name (throws InternalError on a duplicate name).
  void Put(const std::string& name, const Eigen::MatrixXd& matrix);
  // The arrays.bin bytes.
  std::string SerializeArrays() const;
  // Writes <dir>/model.json and <dir>/arrays.bin atomically; replaces an existing folder
  // when overwrite is true, else throws Error if it exists.
  void Save(const std::filesystem::path& dir, bool overwrite = true) const;

 private:
  std::string type_;
  nlohmann::json meta_ = nlohmann::json::object();
  std::map<std::string, Eigen::MatrixXd> arrays_;
};

// Reads and checks a model folder written by ModelWriter.
class ModelReader {
 public:
  // Throws Error naming the file when the folder, manifest or arrays are missing, malformed,
  // of another format version, truncated or fail the checksum.
  static ModelReader Load(const std::filesystem::path& dir);
  // Parses arrays.bin bytes; `where` names the source in errors.
  static std::map<std::string, Eigen::MatrixXd> ParseArrays(const std::string& bytes,
                                                            const std::string& where);

  const std::string& type() const { return type_; }
  const nlohmann::json& meta() const { return meta_; }
  const std::filesystem::path& dir() const { return dir_; }
  // Throws Error unless type() == expected.
  void RequireType(const std::string& expected) const;
  // The named matrix; throws Error when it is missing or (if rows/cols >= 0) of another shape.
  const Eigen::MatrixXd& Get(const std::string& name, long rows = -1, long cols = -1) const;
  // A metadata field (throws Error naming model.json and the key when missing or mistyped).
  // Integers are read exactly (core/json_read.h): 0.5, 2^32 for an int, -1 for a seed are refused.
  template <typename T>
  T Meta(const nlohmann::json& object, const std::string& key) const;

 private:
  std::filesystem::path dir_;
  std::string type_;
  nlohmann::json meta_;
  std::map<std::string, Eigen::MatrixXd> arrays_;
};

// Reads the type field of <dir>/model.json without loading the arrays (for dispatch).
std::string PeekModelType(const std::filesystem::path& dir);

// Typed arrays: the arrays.bin format version 2, for files that are not float64 matrices
// (the landmarks layer's detector weights and view streams). Same file header as above with
// version 2; per array: u32 name length (1..255), name bytes, char[4] scalar type ("f64\0",
// "f32\0", "u8\0\0" or "i64\0"), u32 rank (1..4), rank × u64 dims, then the values in
// row-major order (IEEE-754, bytes, or two's-complement int64). ParseTypedArrays also reads
// version 1 files (each matrix as an f64 array of rank 2), and ModelReader::ParseArrays reads
// version 2 files whose arrays are all f64 of rank 1 or 2: one reader for both versions.
inline constexpr std::uint32_t kTypedArraysVersion = 2;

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

template <typename T>
T ModelReader::Meta(const nlohmann::json& object, const std::string& key) const {
  const std::string where = (dir_ / "model.json").string() + ": field '" + key + "'";
  if (!object.is_object() || !object.contains(key)) throw Error(where + ": missing");
  try {
    return JsonGetExact<T>(object.at(key), (dir_ / "model.json").string(), 0, key);  // integers exactly
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": wrong type (" + e.what() + ")");
  }
}

}  // namespace slowmark::sfa

