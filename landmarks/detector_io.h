// The landmark detector's model folder (docs/design.md §4; landmarks/detector.h, "Model folder"):
// LandmarkDetector::Save and Load (detector_io.cpp), and the options' JSON form that
// model.json carries. model.json: format "slowmark-landmark-detector", kDetectorFormatVersion,
// the camera, the options, per landmark its template, threshold, box sizes (px), context, row
// prior and validation figures, and weights.bin's byte size and checksum; weights.bin: typed
// arrays "w<id>" (f32 cells_h × cells_w × CellDims) and "b<id>" (f32 1). Internal to the
// detector: users call Save and Load.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "landmarks/detector_model.h"

namespace slowmark::detector {

// The options as model.json's "options" object: the fields of DetectorOptions' VisitFields list
// (landmarks/detector_options.h), each part (pyramid, template, ..., anchor_boards, svm) an object.
nlohmann::json OptionsJson(const DetectorOptions& o);

// The options from model.json's "options" object, every field of that list required (a model of
// an older format is refused before, by its format_version). Throws Error naming `where` and the
// field for a missing or mistyped field, or options that fail Check().
DetectorOptions OptionsFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace slowmark::detector
