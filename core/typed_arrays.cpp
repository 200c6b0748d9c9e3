#include "core/typed_arrays.h"

#include <cmath>

#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace slowmark {
namespace {

constexpr char kMagic[8] = {'S', 'M', 'K', 'A', 'R', 'R', 'A', 'Y'};
constexpr std::uint32_t kEndianTag = 0x01020304u;
constexpr char kScalarF64[4] = {'f', '6', '4', '\0'};
constexpr std::size_t kMaxName = 255;

template <typename T>
void Append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// Sequential reader over bytes that checks every size before reading.
class ByteCursor {
 public:
  ByteCursor(const std::string& bytes, std::string where) : bytes_(bytes), where_(std::move(where)) {}
  std::size_t remaining() const { return bytes_.size() - pos_; }
  void Need(std::size_t n, const std::string& what) const {
    if (n > remaining()) {
      std::ostringstream msg;
      msg << where_ << ": truncated at byte " << pos_ << ": " << what << " needs " << n
          << " bytes, " << remaining() << " remain";
      throw Error(msg.str());
    }
  }
  template <typename T>
  T Read(const std::string& what) {
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string ReadBytes(std::size_t n, const std::string& what) {
    Need(n, what);
    std::string out = bytes_.substr(pos_, n);
    pos_ += n;
    return out;
  }
  const char* Take(std::size_t n, const std::string& what) {
    Need(n, what);
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  const std::string& where() const { return where_; }

 private:
  const std::string& bytes_;
  std::string where_;
  std::size_t pos_ = 0;
};

// Reads the file header; returns the version (1 or 2).
std::uint32_t ReadFileHeader(ByteCursor& in) {
  const std::string magic = in.ReadBytes(8, "magic");
  if (std::memcmp(magic.data(), kMagic, 8) != 0)
    throw Error(in.where() + ": not a slowmark array file (bad magic)");
  const auto version = in.Read<std::uint32_t>("version");
  const auto tag = in.Read<std::uint32_t>("endianness tag");
  if (tag != kEndianTag) {
    throw Error(in.where() + ": written with another byte order (endianness tag " +
                std::to_string(tag) + "); only files of this machine's byte order are read");
  }
  if (version != kMatrixArraysVersion && version != kTypedArraysVersion) {
    throw Error(in.where() + ": array format version " + std::to_string(version) +
                " is not supported (this build reads versions " + std::to_string(kMatrixArraysVersion) + " and " +
                std::to_string(kTypedArraysVersion) + ")");
  }
  return version;
}

std::size_t ScalarSize(const std::string& type) {
  if (type == "f64" || type == "i64") return 8;
  if (type == "f32") return 4;
  if (type == "u8") return 1;
  return 0;
}

// Model values are finite: a NaN or an infinity in a matrix is damage (or an edit), never data.
template <typename F>
void CheckFiniteValues(const std::string& bytes, const std::string& where, const std::string& what) {
  const std::size_t n = bytes.size() / sizeof(F);
  for (std::size_t i = 0; i < n; ++i) {
    F v;
    std::memcpy(&v, bytes.data() + i * sizeof(F), sizeof(F));
    if (!std::isfinite(v))
      throw Error(where + ": " + what + ": value #" + std::to_string(i) + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                  " (model values must be finite: the file is damaged or was edited)");
  }
}

void CheckFinite(const TypedArray& a, const std::string& where, const std::string& what) {
  if (a.type == "f64") CheckFiniteValues<double>(a.bytes, where, what);
  if (a.type == "f32") CheckFiniteValues<float>(a.bytes, where, what);
}

// One array entry of a version 1 (f64, rows, cols) or version 2 (typed, rank, dims) file.
std::pair<std::string, TypedArray> ReadArray(ByteCursor& in, std::uint64_t index, std::uint32_t version) {
  const std::string label = "array #" + std::to_string(index);
  const auto name_length = in.Read<std::uint32_t>(label + " name length");
  if (name_length == 0 || name_length > kMaxName)
    throw Error(in.where() + ": " + label + ": bad name length " + std::to_string(name_length));
  const std::string name = in.ReadBytes(name_length, label + " name");
  const std::string what = "array '" + name + "'";
  const std::string scalar = in.ReadBytes(4, what + " scalar type");
  TypedArray a;
  a.type = scalar.substr(0, scalar.find('\0'));
  const std::size_t size = ScalarSize(a.type);
  if (version == kMatrixArraysVersion ? a.type != "f64" : size == 0)
    throw Error(in.where() + ": " + what + ": unsupported scalar type '" + a.type + "'" +
                (version == kMatrixArraysVersion ? " (expected f64)" : ""));
  std::uint32_t rank = 2;
  if (version != kMatrixArraysVersion) {
    rank = in.Read<std::uint32_t>(what + " rank");
    if (rank < 1 || rank > 4) throw Error(in.where() + ": " + what + ": rank " + std::to_string(rank) + " not in 1..4");
  }
  const std::uint64_t limit = std::numeric_limits<Eigen::Index>::max() / sizeof(double);
  std::uint64_t count = 1;
  for (std::uint32_t r = 0; r < rank; ++r) {
    const auto dim = in.Read<std::uint64_t>(what + (version == kMatrixArraysVersion ? (r == 0 ? " rows" : " cols") : " dims"));
    if (dim > limit || (dim != 0 && count > limit / dim))
      throw Error(in.where() + ": " + what + ": shape is too large");
    count *= dim;
    a.shape.push_back(dim);
  }
  const std::uint64_t bytes = count * size;
  in.Need(bytes, what + " values");  // checked before allocating
  a.bytes.assign(in.Take(bytes, what + " values"), bytes);
  CheckFinite(a, in.where(), what);
  return {name, std::move(a)};
}

}  // namespace

bool IsArrayName(const std::string& name) { return !name.empty() && name.size() <= kMaxName; }

std::string SerializeMatrices(const std::map<std::string, Eigen::MatrixXd>& matrices) {
  std::string out(kMagic, 8);
  Append(out, kMatrixArraysVersion);
  Append(out, kEndianTag);
  Append(out, std::uint64_t(matrices.size()));
  for (const auto& [name, matrix] : matrices) {
    SLOWMARK_CHECK(IsArrayName(name)) << "bad array name '" << name << "'";
    Append(out, std::uint32_t(name.size()));
    out += name;
    out.append(kScalarF64, 4);
    Append(out, std::uint64_t(matrix.rows()));
    Append(out, std::uint64_t(matrix.cols()));
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = matrix;
    out.append(reinterpret_cast<const char*>(row_major.data()),
               std::size_t(row_major.size()) * sizeof(double));
  }
  return out;
}

std::map<std::string, Eigen::MatrixXd> ParseMatrices(const std::string& bytes, const std::string& where) {
  std::map<std::string, Eigen::MatrixXd> arrays;
  for (auto& [name, a] : ParseTypedArrays(bytes, where)) {
    if (a.type != "f64" || a.shape.size() > 2)
      throw Error(where + ": array '" + name + "': " + a.type + " of rank " + std::to_string(a.shape.size()) +
                  " is not a float64 matrix");
    const auto rows = static_cast<Eigen::Index>(a.shape[0]);
    const auto cols = static_cast<Eigen::Index>(a.shape.size() == 2 ? a.shape[1] : 1);
    Eigen::MatrixXd matrix(rows, cols);
    if (rows > 0 && cols > 0) {  // an empty array needs no copy (0 x 2^59 would loop 2^59 times)
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major(rows, cols);
      std::memcpy(row_major.data(), a.bytes.data(), a.bytes.size());
      matrix = row_major;
    }
    arrays.emplace(name, std::move(matrix));
  }
  return arrays;
}

std::map<std::string, TypedArray> ParseTypedArrays(const std::string& bytes, const std::string& where) {
  ByteCursor in(bytes, where);
  const std::uint32_t version = ReadFileHeader(in);
  const auto count = in.Read<std::uint64_t>("array count");
  // Each array needs at least 4 + 1 + 4 + 12 bytes: bound the count before looping.
  if (count > in.remaining() / 21) throw Error(where + ": array count " + std::to_string(count) + " exceeds the file size");
  std::map<std::string, TypedArray> arrays;
  for (std::uint64_t i = 0; i < count; ++i) {
    auto entry = ReadArray(in, i, version);
    if (!arrays.emplace(entry.first, std::move(entry.second)).second)
      throw Error(where + ": duplicate array '" + entry.first + "'");
  }
  if (in.remaining() != 0)
    throw Error(where + ": " + std::to_string(in.remaining()) + " unexpected bytes after the last array");
  return arrays;
}

std::uint64_t TypedArray::Count() const {
  std::uint64_t n = 1;
  for (std::uint64_t d : shape) n *= d;
  return n;
}

std::vector<float> TypedArray::F32() const {
  SLOWMARK_CHECK(type == "f32") << type;
  std::vector<float> v(static_cast<std::size_t>(Count()));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
  return v;
}

std::vector<std::int64_t> TypedArray::I64() const {
  SLOWMARK_CHECK(type == "i64") << type;
  std::vector<std::int64_t> v(static_cast<std::size_t>(Count()));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(std::int64_t));
  return v;
}

void TypedArrayWriter::Put(const std::string& name, TypedArray array) {
  SLOWMARK_CHECK(IsArrayName(name)) << "bad array name '" << name << "'";
  SLOWMARK_CHECK(!array.shape.empty() && array.shape.size() <= 4) << name;
  SLOWMARK_CHECK(array.bytes.size() == array.Count() * ScalarSize(array.type)) << name;
  for (const auto& a : arrays_) SLOWMARK_CHECK(a.first != name) << "duplicate array name '" << name << "'";
  arrays_.emplace_back(name, std::move(array));
}

void TypedArrayWriter::PutF32(const std::string& name, const std::vector<float>& values,
                              const std::vector<std::uint64_t>& shape) {
  Put(name, {"f32", shape, std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float))});
}

void TypedArrayWriter::PutU8(const std::string& name, const std::string& bytes, const std::vector<std::uint64_t>& shape) {
  Put(name, {"u8", shape, bytes});
}

void TypedArrayWriter::PutI64(const std::string& name, const std::vector<std::int64_t>& values,
                              const std::vector<std::uint64_t>& shape) {
  Put(name, {"i64", shape,
             std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(std::int64_t))});
}

std::string TypedArrayWriter::Serialize() const {
  std::string out(kMagic, 8);
  Append(out, kTypedArraysVersion);
  Append(out, kEndianTag);
  Append(out, std::uint64_t(arrays_.size()));
  for (const auto& [name, a] : arrays_) {
    Append(out, std::uint32_t(name.size()));
    out += name;
    char type[4] = {0, 0, 0, 0};
    std::memcpy(type, a.type.data(), std::min<std::size_t>(a.type.size(), 4));
    out.append(type, 4);
    Append(out, std::uint32_t(a.shape.size()));
    for (std::uint64_t d : a.shape) Append(out, d);
    out += a.bytes;
  }
  return out;
}

const TypedArray& RequireArray(const std::map<std::string, TypedArray>& arrays, const std::string& name,
                               const std::string& type, const std::vector<long>& shape, const std::string& where) {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw Error(where + ": missing array '" + name + "'");
  const TypedArray& a = it->second;
  if (a.type != type) throw Error(where + ": array '" + name + "' is " + a.type + ", expected " + type);
  bool ok = a.shape.size() == shape.size();
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape[i] == std::uint64_t(shape[i]);
  if (!ok) {
    std::string got;
    for (auto d : a.shape) got += (got.empty() ? "" : "x") + std::to_string(d);
    throw Error(where + ": array '" + name + "' has shape " + got + ", not the expected one");
  }
  return a;
}

}  // namespace slowmark
