// Binary array files of the landmarks layer (DESIGN.md §4 model rules): detector weights and
// view streams.
//
// Layout (integers unsigned, in the byte order named by the endianness tag):
//   file header : char[8] "SMKLMBIN", u32 version (= 1), u32 endianness tag 0x01020304,
//                 u64 array count
//   per array   : u32 name length (1..255), name bytes, char[4] scalar type ("f32\0",
//                 "u8\0\0" or "i64\0"), u32 rank (1..4), rank × u64 dims, then the values
//                 in row-major order (IEEE-754 float32, bytes, or two's-complement int64)
// The reader checks every length against the bytes that remain before it allocates, and
// names the file and the array in every error. Writers store the FNV-1a-64 checksum and byte
// size of the file in the folder's manifest (model.json / views.json), which readers verify.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace slowmark {

inline constexpr std::uint32_t kArrayFileVersion = 1;

struct Array {
  std::string type;                  // "f32", "u8" or "i64"
  std::vector<std::uint64_t> shape;  // 1..4 dims
  std::string bytes;                 // raw values, row-major
  std::uint64_t Count() const;       // product of shape
  std::vector<float> F32() const;    // values (type must be f32)
  std::vector<std::int64_t> I64() const;
};

class ArrayFileWriter {
 public:
  void PutF32(const std::string& name, const std::vector<float>& values, const std::vector<std::uint64_t>& shape);
  void PutU8(const std::string& name, const std::string& bytes, const std::vector<std::uint64_t>& shape);
  void PutI64(const std::string& name, const std::vector<std::int64_t>& values, const std::vector<std::uint64_t>& shape);
  std::string Serialize() const;

 private:
  void Put(const std::string& name, Array array);
  std::vector<std::pair<std::string, Array>> arrays_;
};

// Parses the bytes of an array file; `where` (the file name) is named in errors.
std::map<std::string, Array> ParseArrayFile(const std::string& bytes, const std::string& where);
// The named array of the expected type and shape (a dim < 0 matches any size); throws Error.
const Array& RequireArray(const std::map<std::string, Array>& arrays, const std::string& name,
                          const std::string& type, const std::vector<long>& shape, const std::string& where);

// FNV-1a 64-bit hash, as 16 lowercase hex digits (the manifests' checksum).
std::string Fnv1a64Hex(const std::string& bytes);

}  // namespace slowmark
