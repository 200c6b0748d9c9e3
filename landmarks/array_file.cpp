#include "landmarks/array_file.h"

#include <cstring>

#include "core/error.h"

namespace slowmark {
namespace {
constexpr char kMagic[8] = {'S', 'M', 'K', 'L', 'M', 'B', 'I', 'N'};
constexpr std::uint32_t kEndianTag = 0x01020304u;

size_t ScalarSize(const std::string& type) {
  if (type == "f32") return 4;
  if (type == "u8") return 1;
  if (type == "i64") return 8;
  return 0;
}

template <typename T>
void Append(std::string* out, T value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Cursor {
 public:
  Cursor(const std::string& bytes, const std::string& where) : bytes_(bytes), where_(where) {}
  template <typename T>
  T Read(const std::string& what) {
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string Take(std::uint64_t n, const std::string& what) {
    Need(n, what);
    std::string s = bytes_.substr(pos_, size_t(n));
    pos_ += size_t(n);
    return s;
  }
  void Need(std::uint64_t n, const std::string& what) const {
    if (n > bytes_.size() - pos_)
      throw Error(where_ + ": truncated: " + what + " needs " + std::to_string(n) + " bytes, " +
                  std::to_string(bytes_.size() - pos_) + " remain");
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  const std::string& where_;
  size_t pos_ = 0;
};
}  // namespace

std::uint64_t Array::Count() const {
  std::uint64_t n = 1;
  for (std::uint64_t d : shape) n *= d;
  return n;
}

std::vector<float> Array::F32() const {
  SLOWMARK_CHECK(type == "f32") << type;
  std::vector<float> v(static_cast<size_t>(Count()));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

std::vector<std::int64_t> Array::I64() const {
  SLOWMARK_CHECK(type == "i64") << type;
  std::vector<std::int64_t> v(static_cast<size_t>(Count()));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * 8);
  return v;
}

void ArrayFileWriter::Put(const std::string& name, Array array) {
  SLOWMARK_CHECK(!name.empty() && name.size() <= 255) << name;
  SLOWMARK_CHECK(!array.shape.empty() && array.shape.size() <= 4) << name;
  SLOWMARK_CHECK(array.bytes.size() == array.Count() * ScalarSize(array.type)) << name;
  for (const auto& a : arrays_) SLOWMARK_CHECK(a.first != name) << "duplicate array " << name;
  arrays_.emplace_back(name, std::move(array));
}

void ArrayFileWriter::PutF32(const std::string& name, const std::vector<float>& values,
                             const std::vector<std::uint64_t>& shape) {
  Put(name, {"f32", shape, std::string(reinterpret_cast<const char*>(values.data()), values.size() * 4)});
}

void ArrayFileWriter::PutU8(const std::string& name, const std::string& bytes, const std::vector<std::uint64_t>& shape) {
  Put(name, {"u8", shape, bytes});
}

void ArrayFileWriter::PutI64(const std::string& name, const std::vector<std::int64_t>& values,
                             const std::vector<std::uint64_t>& shape) {
  Put(name, {"i64", shape, std::string(reinterpret_cast<const char*>(values.data()), values.size() * 8)});
}

std::string ArrayFileWriter::Serialize() const {
  std::string out(kMagic, 8);
  Append(&out, kArrayFileVersion);
  Append(&out, kEndianTag);
  Append(&out, std::uint64_t(arrays_.size()));
  for (const auto& [name, a] : arrays_) {
    Append(&out, std::uint32_t(name.size()));
    out += name;
    char type[4] = {0, 0, 0, 0};
    std::memcpy(type, a.type.data(), a.type.size());
    out.append(type, 4);
    Append(&out, std::uint32_t(a.shape.size()));
    for (std::uint64_t d : a.shape) Append(&out, d);
    out += a.bytes;
  }
  return out;
}

std::map<std::string, Array> ParseArrayFile(const std::string& bytes, const std::string& where) {
  Cursor in(bytes, where);
  if (in.Take(8, "the file header") != std::string(kMagic, 8))
    throw Error(where + ": not a slowmark landmarks array file (bad magic)");
  const auto version = in.Read<std::uint32_t>("the version");
  if (version != kArrayFileVersion)
    throw Error(where + ": array file version " + std::to_string(version) + " (this slowmark reads " +
                std::to_string(kArrayFileVersion) + ")");
  if (in.Read<std::uint32_t>("the endianness tag") != kEndianTag)
    throw Error(where + ": written with another byte order (endianness tag mismatch)");
  const auto count = in.Read<std::uint64_t>("the array count");
  std::map<std::string, Array> arrays;
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto name_length = in.Read<std::uint32_t>("array " + std::to_string(i) + "'s name length");
    if (name_length < 1 || name_length > 255)
      throw Error(where + ": array " + std::to_string(i) + ": bad name length " + std::to_string(name_length));
    const std::string name = in.Take(name_length, "array " + std::to_string(i) + "'s name");
    Array a;
    const std::string type = in.Take(4, "array '" + name + "' type");
    a.type = type.substr(0, type.find('\0'));
    const size_t scalar = ScalarSize(a.type);
    if (scalar == 0) throw Error(where + ": array '" + name + "': unknown scalar type '" + a.type + "'");
    const auto rank = in.Read<std::uint32_t>("array '" + name + "' rank");
    if (rank < 1 || rank > 4) throw Error(where + ": array '" + name + "': rank " + std::to_string(rank) + " not in 1..4");
    std::uint64_t n = 1;
    for (std::uint32_t r = 0; r < rank; ++r) {
      a.shape.push_back(in.Read<std::uint64_t>("array '" + name + "' shape"));
      if (a.shape.back() != 0 && n > (std::uint64_t(1) << 40) / a.shape.back())
        throw Error(where + ": array '" + name + "': shape too large");
      n *= a.shape.back();
    }
    a.bytes = in.Take(n * scalar, "array '" + name + "' values");  // checks the length first
    if (!arrays.emplace(name, std::move(a)).second) throw Error(where + ": duplicate array '" + name + "'");
  }
  if (!in.AtEnd()) throw Error(where + ": trailing bytes after the last array");
  return arrays;
}

const Array& RequireArray(const std::map<std::string, Array>& arrays, const std::string& name, const std::string& type,
                          const std::vector<long>& shape, const std::string& where) {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw Error(where + ": missing array '" + name + "'");
  const Array& a = it->second;
  if (a.type != type) throw Error(where + ": array '" + name + "' is " + a.type + ", expected " + type);
  bool ok = a.shape.size() == shape.size();
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape[i] == std::uint64_t(shape[i]);
  if (!ok) {
    std::string got;
    for (auto d : a.shape) got += (got.empty() ? "" : "x") + std::to_string(d);
    throw Error(where + ": array '" + name + "' has shape " + got + ", not the expected one");
  }
  return a;
}

std::string Fnv1a64Hex(const std::string& bytes) {
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

}  // namespace slowmark
