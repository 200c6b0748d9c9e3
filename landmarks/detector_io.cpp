#include "landmarks/detector_io.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_read.h"
#include "core/model_folder.h"
#include "core/options.h"
#include "core/typed_arrays.h"
#include "landmarks/detector.h"
#include "landmarks/feature_pyramid.h"
#include "landmarks/landmark_check.h"

namespace slowmark {
namespace detector {
namespace {

constexpr const char* kFormat = "slowmark-landmark-detector";
constexpr const char* kWeightsFile = "weights.bin";

}  // namespace

namespace {

// Options structs as JSON objects, field by field through their VisitFields lists.
template <typename O>
nlohmann::json FieldsJson(const O& o);

template <typename T>
nlohmann::json FieldJson(const T& value) {
  if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::vector<double>>)
    return FieldsJson(value);
  else
    return value;
}

template <typename O>
nlohmann::json FieldsJson(const O& o) {
  nlohmann::json j = nlohmann::json::object();
  VisitFields(o, [&j](const char* name, const auto& value) { j[name] = FieldJson(value); });
  return j;
}

// Reads every field of `o` from `j`; a missing or mistyped field throws Error naming `where` and it.
template <typename O>
void ReadFields(const nlohmann::json& j, const std::string& where, O* o);

template <typename T>
void ReadField(const nlohmann::json& j, const std::string& key, const std::string& where, T* value) {
  if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::vector<double>>)
    ReadFields(JsonField<nlohmann::json>(j, key, where), where + " " + key, value);
  else
    *value = JsonField<T>(j, key, where);
}

template <typename O>
void ReadFields(const nlohmann::json& j, const std::string& where, O* o) {
  if (!j.is_object()) throw Error(where + ": must be an object");
  VisitFields(*o, [&](const char* name, auto& value) { ReadField(j, name, where, &value); });
}

}  // namespace

nlohmann::json OptionsJson(const DetectorOptions& o) { return FieldsJson(o); }

DetectorOptions OptionsFromJson(const nlohmann::json& j, const std::string& where) {
  DetectorOptions o;
  ReadFields(j, where, &o);
  try {
    o.Check();
  } catch (const UsageError& e) {
    throw Error(where + ": options: " + e.what());
  }
  return o;
}

}  // namespace detector

using namespace detector;

void LandmarkDetector::Save(const std::filesystem::path& dir, bool overwrite) const {
  TypedArrayWriter arrays;
  nlohmann::json landmarks = nlohmann::json::array();
  for (const LandmarkModel& m : models_) {
    arrays.PutF32("w" + std::to_string(m.id), m.weights,
                  {std::uint64_t(m.cells_h), std::uint64_t(m.cells_w), std::uint64_t(CellDims(options_))});
    arrays.PutF32("b" + std::to_string(m.id), {m.bias}, {1});
    landmarks.push_back({{"id", m.id},
                         {"name", m.name},
                         {"cells", {m.cells_w, m.cells_h}},
                         {"threshold", m.threshold},
                         {"box_height_range", {m.min_box_h, m.max_box_h}},
                         {"max_box_width", m.max_box_w},
                         {"view_box", {m.view_w, m.view_h}},
                         {"context", m.context},
                         {"context_width", m.context_width},
                         {"row_prior", {m.prior_a, m.prior_b, m.prior_tolerance}},
                         {"positives", m.positives},
                         {"negatives", m.negatives},
                         {"validation", {{"frames", m.validation_frames},
                                         {"recall", m.validation_recall},
                                         {"precision", m.validation_precision},
                                         {"far_recall", m.far_recall},
                                         {"far_score", m.far_score}}},
                         // derived from the figures above; not read back
                         {"check", TrainVerdict(m.validation_frames, m.validation_recall, m.validation_precision).ToJson()}});
  }
  const std::string bytes = arrays.Serialize();
  nlohmann::json j = {{"format", kFormat},
                      {"format_version", kDetectorFormatVersion},
                      {"kind", "hog31-linear-svm"},
                      {"camera", camera_.ToJson()},
                      {"options", OptionsJson(options_)},
                      {"landmarks", landmarks},
                      {"files", {{kWeightsFile, FileEntry(bytes)}}}};
  AtomicDirectory folder(dir, overwrite);
  WriteFileAtomic(folder.path() / kWeightsFile, bytes);
  WriteSealedManifest(folder, "model.json", j);
  folder.Commit();
}

namespace {

// One landmark's model from its entry in model.json's "landmarks" (`where`) and its arrays in
// weights.bin (`weights_file`), with `options`' cell size.
LandmarkModel ModelFromJson(const nlohmann::json& l, const std::string& where,
                            const std::map<std::string, TypedArray>& arrays, const std::string& weights_file,
                            const DetectorOptions& options) {
  LandmarkModel m;
  m.id = JsonField<int>(l, "id", where);
  m.name = JsonField<std::string>(l, "name", where);
  const auto cells = JsonField<std::vector<int>>(l, "cells", where);
  if (cells.size() != 2 || cells[0] < 1 || cells[1] < 1 || cells[0] > 64 || cells[1] > 64)
    throw Error(where + ": field 'cells': must be two sizes in 1..64");
  m.cells_w = cells[0];
  m.cells_h = cells[1];
  m.threshold = JsonField<double>(l, "threshold", where);
  const auto range = JsonField<std::vector<double>>(l, "box_height_range", where);
  if (range.size() != 2 || !(range[0] > 0) || range[1] < range[0])
    throw Error(where + ": field 'box_height_range': must be [min, max] px > 0");
  m.min_box_h = range[0];
  m.max_box_h = range[1];
  m.max_box_w = JsonField<double>(l, "max_box_width", where);
  const auto view = JsonField<std::vector<double>>(l, "view_box", where);
  if (view.size() != 2 || !(view[0] > 0) || !(view[1] > 0)) throw Error(where + ": field 'view_box': must be [w, h] px > 0");
  m.view_w = view[0];
  m.view_h = view[1];
  m.context = JsonField<double>(l, "context", where);
  if (!(m.context >= 1 && m.context <= 3)) throw Error(where + ": field 'context': must be in [1, 3]");
  m.context_width = JsonField<double>(l, "context_width", where);
  if (!(m.context_width >= 1 && m.context_width <= 3))
    throw Error(where + ": field 'context_width': must be in [1, 3]");
  const auto prior = JsonField<std::vector<double>>(l, "row_prior", where);
  if (prior.size() != 3 || !std::isfinite(prior[0]) || !std::isfinite(prior[1]) || !(prior[2] >= 0))
    throw Error(where + ": field 'row_prior': must be [a, b, tolerance] (centre row = a + b * height, px)");
  m.prior_a = prior[0];
  m.prior_b = prior[1];
  m.prior_tolerance = prior[2];
  m.positives = JsonField<long>(l, "positives", where);
  m.negatives = JsonField<long>(l, "negatives", where);
  const nlohmann::json v = JsonField<nlohmann::json>(l, "validation", where);
  m.validation_frames = JsonField<long>(v, "frames", where);
  m.validation_recall = JsonField<double>(v, "recall", where);
  m.validation_precision = JsonField<double>(v, "precision", where);
  m.far_recall = JsonField<double>(v, "far_recall", where);
  m.far_score = JsonField<double>(v, "far_score", where);
  m.weights = RequireArray(arrays, "w" + std::to_string(m.id), "f32", {m.cells_h, m.cells_w, CellDims(options)}, weights_file).F32();
  m.bias = RequireArray(arrays, "b" + std::to_string(m.id), "f32", {1}, weights_file).F32()[0];
  return m;
}

}  // namespace

LandmarkDetector LandmarkDetector::Load(const std::filesystem::path& dir) {
  const std::string manifest = (dir / "model.json").string();
  const nlohmann::json j = ReadModelManifest(
      dir, {"model.json", kFormat, kDetectorFormatVersion, "a landmark detector",
            "a model from another slowmark version: train it again"});
  const DetectorOptions options = OptionsFromJson(JsonField<nlohmann::json>(j, "options", manifest), manifest + " options");
  const CameraModel camera = CameraModel::FromJson(JsonField<nlohmann::json>(j, "camera", manifest), manifest);
  const std::string weights_file = (dir / kWeightsFile).string();
  const nlohmann::json files = JsonField<nlohmann::json>(j, "files", manifest);
  const nlohmann::json entry = JsonField<nlohmann::json>(files, kWeightsFile, manifest + " files");
  const std::string bytes = ReadListedFile(dir, kWeightsFile, entry, manifest);
  const auto arrays = ParseTypedArrays(bytes, weights_file);
  std::vector<LandmarkModel> models;
  std::set<int> ids;
  for (const nlohmann::json& l : JsonField<nlohmann::json>(j, "landmarks", manifest)) {
    const std::string where = manifest + " landmarks";
    const int id = JsonField<int>(l, "id", where);
    if (!ids.insert(id).second) throw Error(where + ": duplicate landmark id " + std::to_string(id));
    models.push_back(ModelFromJson(l, where, arrays, weights_file, options));
  }
  if (models.empty()) throw Error(manifest + ": field 'landmarks': no landmark models");
  return LandmarkDetector(options, camera, std::move(models));
}

}  // namespace slowmark
