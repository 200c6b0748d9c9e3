// Model folders (docs/design.md §4): a folder-shaped output with a JSON manifest that names its
// format and version and lists its files with their byte sizes and FNV-1a-64 checksums
// (core/checksum.h), the manifest itself sealed by its own checksum.
//
// Why here: the SFA models, the binary prior, the landmark detector and the view streams all
// keep this one shape, so the sfa, binary and landmarks layers read and write it through core.
//
// Two levels:
//  - ReadModelManifest / ReadListedFile / WriteSealedManifest: the manifest rules for any folder
//    (the detector's model.json + weights.bin, the view streams' views.json + landmark_<id>.bin).
//    A reader refuses, naming the file and the field: a missing folder, malformed JSON, another
//    format, another format version, a broken seal, a listed file that is not a plain file name
//    of the folder, or whose size or checksum differs from the manifest.
//  - ModelWriter / ModelReader: the float64-matrix model folder of the sfa and binary layers
//    (docs/sfa.md):
//      model.json  — format "slowmark-sfa-model", format_version, the object type, its metadata
//                    (options, shapes, Δ-values, errors), and files.arrays.bin {bytes, fnv1a64,
//                    arrays: name -> [rows, cols]};
//      arrays.bin  — every float64 matrix of the object (core/typed_arrays.h, version 1).
// Saving is atomic (core/atomic_file.h AtomicDirectory): an interrupted save never leaves a
// half-written model.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "core/json_read.h"

namespace slowmark {

class AtomicDirectory;

// What a manifest must state, and the words its errors use.
struct ManifestFormat {
  std::string file;     // the manifest's name in the folder, e.g. "model.json"
  std::string format;   // its "format" field
  int version = 0;      // its "format_version" field
  std::string kind;     // what the folder is, for errors: "a landmark detector"
  std::string again;    // what to do about another version: "train it again"
};

// Reads <dir>/<format.file> and checks the folder, the JSON, the format, the version and the
// seal; throws Error naming the folder or the manifest and the field.
nlohmann::json ReadModelManifest(const std::filesystem::path& dir, const ManifestFormat& format);
// The manifest entry of a file: {"bytes": size, "fnv1a64": checksum}.
nlohmann::json FileEntry(const std::string& bytes);
// Reads <dir>/<name>, listed in `manifest_file` by `entry` (an object with "bytes" and
// "fnv1a64"). Throws Error naming manifest_file and the field when `name` is not a plain file
// name of the folder (never a path elsewhere: /dev/zero would never end) or the entry is
// malformed, and naming the file when its size or checksum differs.
std::string ReadListedFile(const std::filesystem::path& dir, const std::string& name, const nlohmann::json& entry,
                           const std::string& manifest_file);
// Seals `manifest` (core/checksum.h) and writes it as <folder>/<name>, indented, with a newline.
void WriteSealedManifest(const AtomicDirectory& folder, const std::string& name, nlohmann::json manifest);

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
  // Parses arrays.bin bytes (core/typed_arrays.h ParseMatrices); `where` names the source in errors.
  static std::map<std::string, Eigen::MatrixXd> ParseArrays(const std::string& bytes, const std::string& where);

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

}  // namespace slowmark
