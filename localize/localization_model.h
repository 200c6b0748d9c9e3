// The model folder written by `slowmark map` and read by `slowmark localize` (docs/design.md §4).
//
//   model.json          manifest: format name + version, the method, the camera the model was
//                       trained for, the options, each estimator's folder, validation error
//                       and fusion weight, and an FNV-1a-64 checksum of every other file
//   <estimator>/        one sfa-format model folder per estimator (landmark_<id>/, fourier-sfa/)
//   detector/           the landmark detector used for mapping (landmark method)
// Reading checks the version, every checksum and the camera against the recording.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/verdict.h"
#include "localize/estimator.h"

namespace slowmark {

inline constexpr const char* kLocalizationModelFormat = "slowmark-localization-model";
// 2 (2026-12-21): model.json is sealed with its own checksum (core/checksum.h).
inline constexpr int kLocalizationModelVersion = 2;

struct EstimatorEntry {
  std::string name;       // estimates.csv estimator: "landmark/<id>" or "fourier-sfa"
  std::string folder;     // relative to the model folder
  int landmark_id = -1;   // -1 for whole-image estimators
  double weight = 1;      // 1 / validation median error, 1/m
  EstimatorReport report;
  Verdict verdict;        // map's verdict on the landmark (ok, or weak kept with --keep-weak)
};

struct ModelManifest {
  std::string method;     // "landmark-sfa" or "fourier-sfa"
  CameraModel camera;     // what the model was trained on
  nlohmann::json options = nlohmann::json::object();
  std::vector<EstimatorEntry> estimators;
  std::string detector_folder;  // "" when the method needs none
  std::string prior_folder;     // the binary-code prior (ICRA 2010), "" when not built
  nlohmann::json coverage = nlohmann::json::object();  // localize/coverage.h: "total" and per landmark
};

// Writes model.json into `dir`, computing the checksum of every file under it.
void WriteManifest(const std::filesystem::path& dir, const ModelManifest& manifest);
// Reads and verifies model.json and every checksum; errors name the file and field.
ModelManifest ReadManifest(const std::filesystem::path& dir);
// Throws Error unless the recording's camera matches the model's (type and size).
void CheckCameraMatches(const ModelManifest& manifest, const CameraModel& camera, const std::string& recording);

}  // namespace slowmark
