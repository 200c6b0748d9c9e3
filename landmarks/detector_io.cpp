#include "landmarks/detector_io.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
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

nlohmann::json OptionsJson(const DetectorOptions& o) {
  return {{"cell", o.cell},
          {"template_cells", o.template_cells},
          {"max_template_cells", o.max_template_cells},
          {"template_cell_px", o.template_cell_px},
          {"min_template_side", o.min_template_side},
          {"scale_step", o.scale_step},
          {"min_scale_factor", o.min_scale_factor},
          {"max_scale_factor", o.max_scale_factor},
          {"min_level_scale", o.min_level_scale},
          {"augment_scales", o.augment_scales},
          {"stretch", o.stretch},
          {"stretch_scale_every", o.stretch_scale_every},
          {"min_stretched_cell", o.min_stretched_cell},
          {"max_search_stretch", o.max_search_stretch},
          {"max_positive_frames", o.max_positive_frames},
          {"occluded_positives", o.occluded_positives},
          {"random_negatives", o.random_negatives},
          {"hard_rounds", o.hard_rounds},
          {"hard_per_frame", o.hard_per_frame},
          {"mining_frames", o.mining_frames},
          {"negative_iou", o.negative_iou},
          {"validation_every", o.validation_every},
          {"threshold_quantile", o.threshold_quantile},
          {"calibration_frames", o.calibration_frames},
          {"refine_steps", o.refine_steps},
          {"refine_subcell", o.refine_subcell},
          {"context_above_camera", o.context_above_camera},
          {"contexts", o.contexts},
          {"context_widths", o.context_widths},
          {"far_validation_scales", o.far_validation_scales},
          {"row_prior", o.row_prior},
          {"colour", o.colour},
          {"prior_min_tolerance", o.prior_min_tolerance},
          {"prior_tolerance_fraction", o.prior_tolerance_fraction},
          {"svm", {{"c", o.svm.c}, {"positive_weight", o.svm.positive_weight}, {"max_epochs", o.svm.max_epochs},
                   {"tolerance", o.svm.tolerance}, {"bias_feature", o.svm.bias_feature}}},
          {"anchor_boards", {{"hide", o.anchor_boards.hide}, {"mine_shown", o.anchor_boards.mine_shown},
                             {"left", o.anchor_boards.left},
                             {"right", o.anchor_boards.right}, {"top", o.anchor_boards.top},
                             {"bottom", o.anchor_boards.bottom}, {"feather_px", o.anchor_boards.feather_px}}},
          {"random_seed", o.random_seed}};
}

namespace {

template <typename T>
T JsonGet(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Error(where + ": field '" + key + "': missing");
  try {
    return JsonGetExact<T>(j.at(key), where, 0, key);  // integers exactly (core/json_read.h)
  } catch (const nlohmann::json::exception&) {
    throw Error(where + ": field '" + key + "': wrong type (" + j.at(key).dump() + ")");
  }
}

}  // namespace

DetectorOptions OptionsFromJson(const nlohmann::json& j, const std::string& where) {
  DetectorOptions o;
  o.cell = JsonGet<int>(j, "cell", where);
  o.template_cells = JsonGet<int>(j, "template_cells", where);
  // Models before max_template_cells had template_cells for every landmark.
  o.max_template_cells =
      j.contains("max_template_cells") ? JsonGet<int>(j, "max_template_cells", where) : o.template_cells;
  o.template_cell_px = j.contains("template_cell_px") ? JsonGet<double>(j, "template_cell_px", where) : 6.0;
  o.min_template_side = JsonGet<int>(j, "min_template_side", where);
  o.scale_step = JsonGet<double>(j, "scale_step", where);
  o.min_scale_factor = JsonGet<double>(j, "min_scale_factor", where);
  o.max_scale_factor = JsonGet<double>(j, "max_scale_factor", where);
  o.min_level_scale = JsonGet<double>(j, "min_level_scale", where);
  o.augment_scales = JsonGet<std::vector<double>>(j, "augment_scales", where);
  // Models of the first format 3 commit have no stretched levels.
  o.stretch = j.contains("stretch") ? JsonGet<std::vector<double>>(j, "stretch", where) : std::vector<double>{1.0};
  o.stretch_scale_every = j.contains("stretch_scale_every") ? JsonGet<int>(j, "stretch_scale_every", where) : 1;
  o.min_stretched_cell = j.contains("min_stretched_cell") ? JsonGet<double>(j, "min_stretched_cell", where) : 1.0;
  // Models before max_search_stretch searched every stretch they were trained with.
  o.max_search_stretch = j.contains("max_search_stretch") ? JsonGet<double>(j, "max_search_stretch", where) : 8.0;
  o.max_positive_frames = JsonGet<int>(j, "max_positive_frames", where);
  // Models before occluded_positives had none.
  o.occluded_positives = j.contains("occluded_positives") ? JsonGet<int>(j, "occluded_positives", where) : 0;
  o.random_negatives = JsonGet<int>(j, "random_negatives", where);
  o.hard_rounds = JsonGet<int>(j, "hard_rounds", where);
  o.hard_per_frame = JsonGet<int>(j, "hard_per_frame", where);
  o.mining_frames = JsonGet<int>(j, "mining_frames", where);
  o.negative_iou = JsonGet<double>(j, "negative_iou", where);
  o.validation_every = JsonGet<int>(j, "validation_every", where);
  o.threshold_quantile = JsonGet<double>(j, "threshold_quantile", where);
  // Models before calibration_frames were calibrated on the held-out validation frames alone.
  o.calibration_frames = j.contains("calibration_frames") ? JsonGet<int>(j, "calibration_frames", where) : 0;
  // Models before refine_steps kept the pyramid's boxes.
  o.refine_steps = j.contains("refine_steps") ? JsonGet<int>(j, "refine_steps", where) : 0;
  // Models before refine_subcell kept the refinement's grid boxes.
  o.refine_subcell = j.contains("refine_subcell") ? JsonGet<bool>(j, "refine_subcell", where) : false;
  // Models before context_above_camera chose every landmark's context from `contexts`.
  o.context_above_camera = j.contains("context_above_camera") ? JsonGet<double>(j, "context_above_camera", where) : 0.0;
  // Models before contexts had none.
  o.contexts = j.contains("contexts") ? JsonGet<std::vector<double>>(j, "contexts", where) : std::vector<double>{1.0};
  // Models before context_widths grew the width as the height.
  o.context_widths = j.contains("context_widths") ? JsonGet<std::vector<double>>(j, "context_widths", where)
                                                  : std::vector<double>{};
  o.far_validation_scales = j.contains("far_validation_scales")
                                ? JsonGet<std::vector<double>>(j, "far_validation_scales", where)
                                : std::vector<double>{};
  o.row_prior = JsonGet<bool>(j, "row_prior", where);
  o.colour = JsonGet<bool>(j, "colour", where);
  o.prior_min_tolerance = JsonGet<double>(j, "prior_min_tolerance", where);
  o.prior_tolerance_fraction = JsonGet<double>(j, "prior_tolerance_fraction", where);
  const nlohmann::json svm = JsonGet<nlohmann::json>(j, "svm", where);
  o.svm.c = JsonGet<double>(svm, "c", where + " svm");
  o.svm.positive_weight = JsonGet<double>(svm, "positive_weight", where + " svm");
  o.svm.max_epochs = JsonGet<int>(svm, "max_epochs", where + " svm");
  o.svm.tolerance = JsonGet<double>(svm, "tolerance", where + " svm");
  o.svm.bias_feature = JsonGet<double>(svm, "bias_feature", where + " svm");
  o.random_seed = JsonGet<std::uint64_t>(j, "random_seed", where);
  // Models before anchor_boards were trained on the frames as recorded.
  o.anchor_boards.hide = false;
  if (j.contains("anchor_boards")) {
    const nlohmann::json b = JsonGet<nlohmann::json>(j, "anchor_boards", where);
    o.anchor_boards.hide = JsonGet<bool>(b, "hide", where + " anchor_boards");
    o.anchor_boards.mine_shown = JsonGet<bool>(b, "mine_shown", where + " anchor_boards");
    o.anchor_boards.left = JsonGet<double>(b, "left", where + " anchor_boards");
    o.anchor_boards.right = JsonGet<double>(b, "right", where + " anchor_boards");
    o.anchor_boards.top = JsonGet<double>(b, "top", where + " anchor_boards");
    o.anchor_boards.bottom = JsonGet<double>(b, "bottom", where + " anchor_boards");
    o.anchor_boards.feather_px = JsonGet<double>(b, "feather_px", where + " anchor_boards");
  }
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
  m.id = JsonGet<int>(l, "id", where);
  m.name = JsonGet<std::string>(l, "name", where);
  const auto cells = JsonGet<std::vector<int>>(l, "cells", where);
  if (cells.size() != 2 || cells[0] < 1 || cells[1] < 1 || cells[0] > 64 || cells[1] > 64)
    throw Error(where + ": field 'cells': must be two sizes in 1..64");
  m.cells_w = cells[0];
  m.cells_h = cells[1];
  m.threshold = JsonGet<double>(l, "threshold", where);
  const auto range = JsonGet<std::vector<double>>(l, "box_height_range", where);
  if (range.size() != 2 || !(range[0] > 0) || range[1] < range[0])
    throw Error(where + ": field 'box_height_range': must be [min, max] px > 0");
  m.min_box_h = range[0];
  m.max_box_h = range[1];
  m.max_box_w = JsonGet<double>(l, "max_box_width", where);
  const auto view = JsonGet<std::vector<double>>(l, "view_box", where);
  if (view.size() != 2 || !(view[0] > 0) || !(view[1] > 0)) throw Error(where + ": field 'view_box': must be [w, h] px > 0");
  m.view_w = view[0];
  m.view_h = view[1];
  m.context = l.contains("context") ? JsonGet<double>(l, "context", where) : 1.0;
  if (!(m.context >= 1 && m.context <= 3)) throw Error(where + ": field 'context': must be in [1, 3]");
  m.context_width = l.contains("context_width") ? JsonGet<double>(l, "context_width", where) : m.context;
  if (!(m.context_width >= 1 && m.context_width <= 3))
    throw Error(where + ": field 'context_width': must be in [1, 3]");
  const auto prior = JsonGet<std::vector<double>>(l, "row_prior", where);
  if (prior.size() != 3 || !std::isfinite(prior[0]) || !std::isfinite(prior[1]) || !(prior[2] >= 0))
    throw Error(where + ": field 'row_prior': must be [a, b, tolerance] (centre row = a + b * height, px)");
  m.prior_a = prior[0];
  m.prior_b = prior[1];
  m.prior_tolerance = prior[2];
  m.positives = JsonGet<long>(l, "positives", where);
  m.negatives = JsonGet<long>(l, "negatives", where);
  const nlohmann::json v = JsonGet<nlohmann::json>(l, "validation", where);
  m.validation_frames = JsonGet<long>(v, "frames", where);
  m.validation_recall = JsonGet<double>(v, "recall", where);
  m.validation_precision = JsonGet<double>(v, "precision", where);
  m.far_recall = v.contains("far_recall") ? JsonGet<double>(v, "far_recall", where) : 0.0;
  m.far_score = v.contains("far_score") ? JsonGet<double>(v, "far_score", where) : 0.0;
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
  const DetectorOptions options = OptionsFromJson(JsonGet<nlohmann::json>(j, "options", manifest), manifest + " options");
  const CameraModel camera = CameraModel::FromJson(JsonGet<nlohmann::json>(j, "camera", manifest), manifest);
  const std::string weights_file = (dir / kWeightsFile).string();
  const nlohmann::json files = JsonGet<nlohmann::json>(j, "files", manifest);
  const nlohmann::json entry = JsonGet<nlohmann::json>(files, kWeightsFile, manifest + " files");
  const std::string bytes = ReadListedFile(dir, kWeightsFile, entry, manifest);
  const auto arrays = ParseTypedArrays(bytes, weights_file);
  std::vector<LandmarkModel> models;
  std::set<int> ids;
  for (const nlohmann::json& l : JsonGet<nlohmann::json>(j, "landmarks", manifest)) {
    const std::string where = manifest + " landmarks";
    const int id = JsonGet<int>(l, "id", where);
    if (!ids.insert(id).second) throw Error(where + ": duplicate landmark id " + std::to_string(id));
    models.push_back(ModelFromJson(l, where, arrays, weights_file, options));
  }
  if (models.empty()) throw Error(manifest + ": field 'landmarks': no landmark models");
  return LandmarkDetector(options, camera, std::move(models));
}

}  // namespace slowmark
