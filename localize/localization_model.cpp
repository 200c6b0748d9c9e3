#include "localize/localization_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/json_read.h"
#include "core/model_folder.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

nlohmann::json Checksums(const fs::path& dir) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel == "model.json") continue;
    files[rel] = Fnv1a64Hex(ReadFile(e.path()));
  }
  return files;
}

template <typename T>
T Field(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) ThrowAt(file, 0, key, "missing");
  try {
    return JsonGetExact<T>(j.at(key), file, 0, key);
  } catch (const nlohmann::json::exception& e) {
    ThrowAt(file, 0, key, std::string("wrong type: ") + e.what());
  }
}
}  // namespace

void WriteManifest(const fs::path& dir, const ModelManifest& m) {
  nlohmann::json j;
  j["format"] = kLocalizationModelFormat;
  j["version"] = kLocalizationModelVersion;
  j["method"] = m.method;
  j["camera"] = m.camera.ToJson();
  j["options"] = m.options;
  j["detector"] = m.detector_folder;
  j["prior"] = m.prior_folder;
  j["coverage"] = m.coverage;
  j["estimators"] = nlohmann::json::array();
  for (const EstimatorEntry& e : m.estimators) {
    nlohmann::json x = {{"name", e.name}, {"folder", e.folder}, {"landmark_id", e.landmark_id},
                        {"weight", e.weight}, {"validation_median_m", e.report.validation_median},
                        {"validation_mean_m", e.report.validation_mean}, {"train_median_m", e.report.train_median},
                        {"train_samples", e.report.train_samples},
                        {"validation_samples", e.report.validation_samples}, {"lambda", e.report.lambda}};
    if (e.report.top_degree > 0) {  // landmark SFA: the chosen top layer and view normalization
      x["top_degree"] = e.report.top_degree;
      x["view_normalization"] = e.report.view_normalization;
      x["relit_validation_median_m"] = e.report.relit_validation_median;
      x["knn_k"] = e.report.knn_k;  // 0: ridge alone
      x["knn_features"] = e.report.knn_features;
    }
    if (e.report.constant_validation_median > 0)
      x["constant_validation_median_m"] = e.report.constant_validation_median;
    x.update(e.verdict.ToJson());
    j["estimators"].push_back(x);
  }
  j["files"] = Checksums(dir);
  SealManifest(&j);
  WriteFileAtomic(dir / "model.json", j.dump(2) + "\n");
}

ModelManifest ReadManifest(const fs::path& dir) {
  const std::string file = (dir / "model.json").string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(dir / "model.json"));
  } catch (const nlohmann::json::exception& e) {
    ThrowAt(file, 0, "", std::string("not valid JSON: ") + e.what());
  }
  if (Field<std::string>(j, "format", file) != kLocalizationModelFormat)
    ThrowAt(file, 0, "format", "not a slowmark localization model (run `slowmark map`)");
  const int version = Field<int>(j, "version", file);
  if (version != kLocalizationModelVersion)
    ThrowAt(file, 0, "version", "unknown model version " + std::to_string(version) + " (this slowmark reads " +
                                    std::to_string(kLocalizationModelVersion) + "; run `slowmark map` again)");
  CheckManifestSeal(j, file);
  ModelManifest m;
  m.method = Field<std::string>(j, "method", file);
  m.camera = CameraModel::FromJson(Field<nlohmann::json>(j, "camera", file), file);
  m.options = Field<nlohmann::json>(j, "options", file);
  m.detector_folder = Field<std::string>(j, "detector", file);
  m.prior_folder = j.contains("prior") ? Field<std::string>(j, "prior", file) : "";
  if (j.contains("coverage")) m.coverage = Field<nlohmann::json>(j, "coverage", file);
  for (const auto& e : Field<nlohmann::json>(j, "estimators", file)) {
    EstimatorEntry x;
    x.name = Field<std::string>(e, "name", file);
    x.folder = Field<std::string>(e, "folder", file);
    x.landmark_id = Field<int>(e, "landmark_id", file);
    x.weight = Field<double>(e, "weight", file);
    // A fusion weight (1 / validation error, 1/m): <= 0 would cancel or flip every fused row.
    if (!(std::isfinite(x.weight) && x.weight > 0))
      ThrowAt(file, 0, "estimators[" + std::to_string(m.estimators.size()) + "].weight",
              "must be finite and > 0 (1/m), got " + FormatNumber(x.weight));
    x.report.validation_median = Field<double>(e, "validation_median_m", file);
    x.report.validation_mean = Field<double>(e, "validation_mean_m", file);
    x.report.train_median = Field<double>(e, "train_median_m", file);
    x.report.train_samples = Field<long>(e, "train_samples", file);
    x.report.validation_samples = Field<long>(e, "validation_samples", file);
    x.report.lambda = Field<double>(e, "lambda", file);
    if (e.contains("top_degree")) x.report.top_degree = Field<int>(e, "top_degree", file);
    if (e.contains("view_normalization")) {  // since 2026-12-25; before, normalized_views (true: global)
      x.report.view_normalization = Field<std::string>(e, "view_normalization", file);
    } else if (e.contains("normalized_views")) {
      x.report.view_normalization = Field<bool>(e, "normalized_views", file) ? "global" : "none";
    }
    if (e.contains("relit_validation_median_m"))
      x.report.relit_validation_median = Field<double>(e, "relit_validation_median_m", file);
    if (e.contains("knn_k")) x.report.knn_k = Field<int>(e, "knn_k", file);
    if (e.contains("knn_features")) x.report.knn_features = Field<int>(e, "knn_features", file);
    if (e.contains("constant_validation_median_m"))
      x.report.constant_validation_median = Field<double>(e, "constant_validation_median_m", file);
    if (e.contains("verdict")) {  // models written before the verdicts have none
      const std::string level = Field<std::string>(e, "verdict", file);
      if (level != "ok" && level != "weak" && level != "unusable")
        ThrowAt(file, 0, "verdict", "expected ok, weak or unusable, got '" + level + "'");
      x.verdict.level = level == "ok" ? Verdict::Level::kOk : level == "weak" ? Verdict::Level::kWeak : Verdict::Level::kUnusable;
      x.verdict.reason = e.contains("reason") ? Field<std::string>(e, "reason", file) : "";
      x.verdict.suggestion = e.contains("suggestion") ? Field<std::string>(e, "suggestion", file) : "";
    }
    m.estimators.push_back(x);
  }
  const nlohmann::json files = Field<nlohmann::json>(j, "files", file);
  for (auto it = files.begin(); it != files.end(); ++it) {
    // A file inside the folder: never an absolute path or one through '..' (/dev/zero would
    // never end).
    const fs::path relative(it.key());
    if (relative.empty() || relative.is_absolute() ||
        std::any_of(relative.begin(), relative.end(), [](const fs::path& part) { return part == ".."; }))
      ThrowAt(file, 0, "files", "'" + it.key() + "' is not a path inside the model folder");
    const fs::path p = dir / relative;
    if (!fs::is_regular_file(p)) ThrowAt(file, 0, "files", "'" + it.key() + "' is missing from the model folder");
    if (!it.value().is_string() || !ChecksumMatches(ReadFile(p), it.value().get<std::string>()))
      ThrowAt(file, 0, "files", "'" + it.key() + "' fails its checksum (the model folder was modified or is damaged)");
  }
  return m;
}

void CheckCameraMatches(const ModelManifest& m, const CameraModel& camera, const std::string& recording) {
  if (m.camera.type != camera.type || m.camera.width != camera.width || m.camera.height != camera.height)
    throw Error(recording + ": recording.json: field 'camera': " + ToString(camera.type) + " " +
                std::to_string(camera.width) + "x" + std::to_string(camera.height) + ", but the model was trained on " +
                ToString(m.camera.type) + " " + std::to_string(m.camera.width) + "x" + std::to_string(m.camera.height) +
                " (map again with a matching recording)");
}

}  // namespace slowmark
