#include "core/model_folder.h"

#include <sstream>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/typed_arrays.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

const ManifestFormat& SfaModelFormat() {
  static const ManifestFormat format{"model.json", kModelFormatName, kModelFormatVersion, "a model folder",
                                     "fit or train the model again"};
  return format;
}

void CheckFormat(const nlohmann::json& manifest, const std::string& file, const ManifestFormat& f) {
  if (!manifest.is_object() || !manifest.contains("format") || manifest.at("format") != f.format)
    throw Error(file + ": field 'format': not " + f.kind + " (expected \"" + f.format + "\"" +
                (manifest.is_object() && manifest.contains("format") ? ", got " + manifest.at("format").dump() : "") +
                ")");
  if (!manifest.contains("format_version")) throw Error(file + ": field 'format_version': missing");
  const nlohmann::json& version = manifest.at("format_version");
  if (!version.is_number_integer() || version != f.version)
    throw Error(file + ": field 'format_version': version " + version.dump() +
                " is not supported (this build reads version " + std::to_string(f.version) + "; " + f.again + ")");
  CheckManifestSeal(manifest, file);
}

}  // namespace

nlohmann::json ReadModelManifest(const fs::path& dir, const ManifestFormat& format) {
  if (!fs::is_directory(dir))
    throw Error(dir.string() + ": not " + format.kind + " (missing or not a directory)");
  const std::string file = (dir / format.file).string();
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(ReadFile(dir / format.file));
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range 406 for a number beyond double's range
    throw Error(file + ": malformed JSON (" + std::string(e.what()) + ")");
  }
  CheckFormat(manifest, file, format);
  return manifest;
}

nlohmann::json FileEntry(const std::string& bytes) { return {{"bytes", bytes.size()}, {"fnv1a64", Fnv1a64Hex(bytes)}}; }

std::string ReadListedFile(const fs::path& dir, const std::string& name, const nlohmann::json& entry,
                           const std::string& manifest_file) {
  if (name.empty() || name == "." || name == ".." || fs::path(name).filename() != name)
    throw Error(manifest_file + ": field 'file': '" + name + "' is not a file name in the folder");
  const auto stated_bytes = JsonField<std::uint64_t>(entry, "bytes", manifest_file);
  const auto checksum = JsonField<std::string>(entry, "fnv1a64", manifest_file);
  const fs::path path = dir / name;
  const std::string bytes = ReadFile(path);
  if (stated_bytes != bytes.size())
    throw Error(path.string() + ": size " + std::to_string(bytes.size()) + " bytes differs from the manifest's " +
                std::to_string(stated_bytes) + " (truncated or replaced file)");
  if (!ChecksumMatches(bytes, checksum)) throw Error(path.string() + ": checksum mismatch (corrupted or edited file)");
  return bytes;
}

void WriteSealedManifest(const AtomicDirectory& folder, const std::string& name, nlohmann::json manifest) {
  SealManifest(&manifest);
  WriteFileAtomic(folder.path() / name, manifest.dump(2) + "\n");
}

ModelWriter::ModelWriter(std::string type) : type_(std::move(type)) {}

void ModelWriter::Put(const std::string& name, const Eigen::MatrixXd& matrix) {
  SLOWMARK_CHECK(IsArrayName(name)) << "bad array name '" << name << "'";
  const bool inserted = arrays_.emplace(name, matrix).second;
  SLOWMARK_CHECK(inserted) << "duplicate array name '" << name << "'";
}

std::string ModelWriter::SerializeArrays() const { return SerializeMatrices(arrays_); }

void ModelWriter::Save(const fs::path& dir, bool overwrite) const {
  const std::string arrays = SerializeArrays();
  nlohmann::json manifest;
  manifest["format"] = kModelFormatName;
  manifest["format_version"] = kModelFormatVersion;
  manifest["type"] = type_;
  manifest["meta"] = meta_;
  nlohmann::json shapes = nlohmann::json::object();
  for (const auto& [name, matrix] : arrays_) shapes[name] = {matrix.rows(), matrix.cols()};
  manifest["files"]["arrays.bin"] = FileEntry(arrays);
  manifest["files"]["arrays.bin"]["arrays"] = shapes;
  AtomicDirectory folder(dir, overwrite);
  WriteFileAtomic(folder.path() / "arrays.bin", arrays);
  WriteSealedManifest(folder, "model.json", manifest);
  folder.Commit();
}

std::map<std::string, Eigen::MatrixXd> ModelReader::ParseArrays(const std::string& bytes, const std::string& where) {
  return ParseMatrices(bytes, where);
}

ModelReader ModelReader::Load(const fs::path& dir) {
  const nlohmann::json manifest = ReadModelManifest(dir, SfaModelFormat());
  const std::string manifest_file = (dir / "model.json").string();
  ModelReader reader;
  reader.dir_ = dir;
  reader.type_ = JsonField<std::string>(manifest, "type", manifest_file);
  reader.meta_ = manifest.contains("meta") ? manifest.at("meta") : nlohmann::json::object();
  const nlohmann::json* entry = nullptr;
  if (manifest.contains("files") && manifest.at("files").is_object() && manifest.at("files").contains("arrays.bin"))
    entry = &manifest.at("files").at("arrays.bin");
  if (!entry) throw Error(manifest_file + ": field 'files.arrays.bin': missing");
  reader.arrays_ = ParseArrays(ReadListedFile(dir, "arrays.bin", *entry, manifest_file), (dir / "arrays.bin").string());
  return reader;
}

void ModelReader::RequireType(const std::string& expected) const {
  if (type_ != expected)
    throw Error((dir_ / "model.json").string() + ": field 'type': expected '" + expected + "', got '" + type_ + "'");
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
  const nlohmann::json manifest = ReadModelManifest(dir, SfaModelFormat());
  return JsonField<std::string>(manifest, "type", (dir / "model.json").string());
}

}  // namespace slowmark
