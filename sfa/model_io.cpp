#include "sfa/model_io.h"

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"

namespace fs = std::filesystem;

namespace slowmark::sfa {
namespace {

constexpr char kMagic[8] = {'S', 'M', 'K', 'A', 'R', 'R', 'A', 'Y'};
constexpr std::uint32_t kArraysVersion = 1;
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

void ReadFileHeader(ByteCursor& in) {
  const std::string magic = in.ReadBytes(8, "magic");
  if (std::memcmp(magic.data(), kMagic, 8) != 0)
    throw Error(in.where() + ": not a slowmark array file (bad magic)");
  const auto version = in.Read<std::uint32_t>("version");
  const auto tag = in.Read<std::uint32_t>("endianness tag");
  if (tag != kEndianTag) {
    throw Error(in.where() + ": written with another byte order (endianness tag " +
                std::to_string(tag) + "); only files of this machine's byte order are read");
  }
  if (version != kArraysVersion) {
    throw Error(in.where() + ": array format version " + std::to_string(version) +
                " is not supported (this build reads version " + std::to_string(kArraysVersion) +
                ")");
  }
}

std::pair<std::string, Eigen::MatrixXd> ReadArray(ByteCursor& in, std::uint64_t index) {
  const std::string label = "array #" + std::to_string(index);
  const auto name_length = in.Read<std::uint32_t>(label + " name length");
  if (name_length == 0 || name_length > kMaxName)
    throw Error(in.where() + ": " + label + ": bad name length " + std::to_string(name_length));
  const std::string name = in.ReadBytes(name_length, label + " name");
  const std::string what = "array '" + name + "'";
  const std::string scalar = in.ReadBytes(4, what + " scalar type");
  if (std::memcmp(scalar.data(), kScalarF64, 4) != 0)
    throw Error(in.where() + ": " + what + ": unsupported scalar type (expected f64)");
  const auto rows = in.Read<std::uint64_t>(what + " rows");
  const auto cols = in.Read<std::uint64_t>(what + " cols");
  const std::uint64_t limit = std::numeric_limits<Eigen::Index>::max() / sizeof(double);
  if (rows > limit || cols > limit || (cols != 0 && rows > limit / cols))
    throw Error(in.where() + ": " + what + ": shape " + std::to_string(rows) + "x" +
                std::to_string(cols) + " is too large");
  const std::uint64_t bytes = rows * cols * sizeof(double);
  in.Need(bytes, what + " values");  // checked before allocating
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major(
      static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  if (bytes > 0) std::memcpy(row_major.data(), in.Take(bytes, what + " values"), bytes);
  return {name, Eigen::MatrixXd(row_major)};
}

std::string HexChecksum(std::uint64_t value) {
  std::ostringstream out;
  out << std::hex;
  out.width(16);
  out.fill('0');
  out << value;
  return out.str();
}

nlohmann::json ParseManifest(const fs::path& file) {
  const std::string text = ReadFile(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
}

template <typename T>
T ManifestField(const nlohmann::json& manifest, const fs::path& file, const std::string& key) {
  if (!manifest.is_object() || !manifest.contains(key))
    throw Error(file.string() + ": field '" + key + "': missing");
  try {
    return manifest.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error(file.string() + ": field '" + key + "': wrong type");
  }
}

void CheckFormat(const nlohmann::json& manifest, const fs::path& file) {
  const auto format = ManifestField<std::string>(manifest, file, "format");
  if (format != kModelFormatName)
    throw Error(file.string() + ": field 'format': expected '" + kModelFormatName + "', got '" +
                format + "'");
  const int version = ManifestField<int>(manifest, file, "format_version");
  if (version != kModelFormatVersion)
    throw Error(file.string() + ": field 'format_version': version " + std::to_string(version) +
                " is not supported (this build reads version " +
                std::to_string(kModelFormatVersion) + ")");
}

}  // namespace

std::uint64_t Fnv1a64(const std::string& bytes) {
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

ModelWriter::ModelWriter(std::string type) : type_(std::move(type)) {}

void ModelWriter::Put(const std::string& name, const Eigen::MatrixXd& matrix) {
  SLOWMARK_CHECK(!name.empty() && name.size() <= kMaxName) << "bad array name '" << name << "'";
  const bool inserted = arrays_.emplace(name, matrix).second;
  SLOWMARK_CHECK(inserted) << "duplicate array name '" << name << "'";
}

std::string ModelWriter::SerializeArrays() const {
  std::string out(kMagic, 8);
  Append(out, kArraysVersion);
  Append(out, kEndianTag);
  Append(out, std::uint64_t(arrays_.size()));
  for (const auto& [name, matrix] : arrays_) {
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

void ModelWriter::Save(const fs::path& dir, bool overwrite) const {
  const std::string arrays = SerializeArrays();
  nlohmann::json manifest;
  manifest["format"] = kModelFormatName;
  manifest["format_version"] = kModelFormatVersion;
  manifest["type"] = type_;
  manifest["meta"] = meta_;
  nlohmann::json shapes = nlohmann::json::object();
  for (const auto& [name, matrix] : arrays_) shapes[name] = {matrix.rows(), matrix.cols()};
  manifest["files"]["arrays.bin"] = {{"bytes", arrays.size()},
                                     {"fnv1a64", HexChecksum(Fnv1a64(arrays))},
                                     {"arrays", shapes}};
  AtomicDirectory folder(dir, overwrite);
  WriteFileAtomic(folder.path() / "arrays.bin", arrays);
  WriteFileAtomic(folder.path() / "model.json", manifest.dump(2) + "\n");
  folder.Commit();
}

std::map<std::string, Eigen::MatrixXd> ModelReader::ParseArrays(const std::string& bytes,
                                                                const std::string& where) {
  ByteCursor in(bytes, where);
  ReadFileHeader(in);
  const auto count = in.Read<std::uint64_t>("array count");
  // Each array needs at least 4 + 1 + 4 + 16 bytes: bound the count before looping.
  if (count > in.remaining() / 25) throw Error(where + ": array count " + std::to_string(count) + " exceeds the file size");
  std::map<std::string, Eigen::MatrixXd> arrays;
  for (std::uint64_t i = 0; i < count; ++i) {
    auto entry = ReadArray(in, i);
    if (!arrays.emplace(entry.first, std::move(entry.second)).second)
      throw Error(where + ": duplicate array '" + entry.first + "'");
  }
  if (in.remaining() != 0)
    throw Error(where + ": " + std::to_string(in.remaining()) + " unexpected bytes after the last array");
  return arrays;
}

ModelReader ModelReader::Load(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": not a model folder (missing or not a directory)");
  const fs::path manifest_file = dir / "model.json";
  const nlohmann::json manifest = ParseManifest(manifest_file);
  CheckFormat(manifest, manifest_file);
  ModelReader reader;
  reader.dir_ = dir;
  reader.type_ = ManifestField<std::string>(manifest, manifest_file, "type");
  reader.meta_ = manifest.contains("meta") ? manifest.at("meta") : nlohmann::json::object();
  const fs::path arrays_file = dir / "arrays.bin";
  const std::string bytes = ReadFile(arrays_file);
  nlohmann::json entry;
  try {
    entry = manifest.at("files").at("arrays.bin");
  } catch (const nlohmann::json::exception&) {
    throw Error(manifest_file.string() + ": field 'files.arrays.bin': missing");
  }
  const auto expected_bytes = ManifestField<std::uint64_t>(entry, manifest_file, "bytes");
  if (expected_bytes != bytes.size())
    throw Error(arrays_file.string() + ": size " + std::to_string(bytes.size()) +
                " bytes differs from the manifest's " + std::to_string(expected_bytes) +
                " (truncated or replaced file)");
  const auto checksum = ManifestField<std::string>(entry, manifest_file, "fnv1a64");
  if (checksum != HexChecksum(Fnv1a64(bytes)))
    throw Error(arrays_file.string() + ": checksum mismatch (corrupted file)");
  reader.arrays_ = ParseArrays(bytes, arrays_file.string());
  return reader;
}

void ModelReader::RequireType(const std::string& expected) const {
  if (type_ != expected)
    throw Error((dir_ / "model.json").string() + ": field 'type': expected '" + expected +
                "', got '" + type_ + "'");
}

const Eigen::MatrixXd& ModelReader::Get(const std::string& name, long rows, long cols) const {
  const std::string where = (dir_ / "arrays.bin").string() + ": array '" + name + "'";
  const auto it = arrays_.find(name);
  if (it == arrays_.end()) throw Error(where + ": missing");
  if ((rows >= 0 && it->second.rows() != rows) || (cols >= 0 && it->second.cols() != cols)) {
    std::ostringstream msg;
    msg << where << ": shape " << it->second.rows() << "x" << it->second.cols() << ", expected "
        << (rows >= 0 ? std::to_string(rows) : "*") << "x" << (cols >= 0 ? std::to_string(cols) : "*");
    throw Error(msg.str());
  }
  return it->second;
}

std::string PeekModelType(const fs::path& dir) {
  const fs::path manifest_file = dir / "model.json";
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": not a model folder (missing or not a directory)");
  const nlohmann::json manifest = ParseManifest(manifest_file);
  CheckFormat(manifest, manifest_file);
  return ManifestField<std::string>(manifest, manifest_file, "type");
}

}  // namespace slowmark::sfa
