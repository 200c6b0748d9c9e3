// The mapping and localization stages (ICIAP §3.3 and §4; docs/design.md §2):
//   Map       mapping recording (+ landmark detector + views) -> model folder
//   Localize  test recording + model folder -> estimates (per estimator and fused)
// Methods: "landmark-sfa" (one hierarchical SFA network per landmark on its 120x120 views,
// fused by 1 / validation error) and "fourier-sfa" (the whole-panorama baseline).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/recording.h"
#include "core/coverage.h"
#include "localize/estimates.h"
#include "localize/fourier_sfa.h"
#include "localize/landmark_sfa.h"
#include "localize/localization_model.h"
#include "localize/sequences.h"

namespace slowmark {

// The truth (x, y) of each of `frames` (frame ids of rec), m, one row per frame. Throws Error
// naming frames.csv and the frame when one has no truth pose.
RowMatrix TruthPositionsOf(const Recording& rec, const std::vector<long>& frames);

struct MapOptions {
  std::string method = "landmark-sfa";  // landmark-sfa | fourier-sfa
  SplitOptions split;                   // held-out blocks for the validation errors
  FourierSfaOptions fourier;
  LandmarkSfaOptions landmark;
  int batch = 128;                      // frames per batch while extracting features (max 100000)
  bool binary_prior = false;            // also build the binary-code prior (issue 6, ICRA 2010)
  bool overwrite = false;               // replace an existing model folder
  // Skip (with a warning, listed in model.json options.dropped_landmarks) a landmark detected in
  // fewer than landmark.min_views frames instead of failing; map still fails when none is left.
  bool drop_undetected = false;
  // A landmark whose validation median exceeds max_weak_ratio times the constant guess's
  // (ConstantGuessMedian: the garden's size as the held-out views see it) cannot help the
  // fusion: its verdict is `weak` and it is dropped (listed in options.dropped_landmarks),
  // unless keep_weak. map fails only when no landmark is left.
  double max_weak_ratio = 0.5;
  bool keep_weak = false;
  CoverageOptions coverage;             // where the map holds (localize/coverage.h)
  void Check() const;
};

struct MapReport {
  ModelManifest manifest;
  CoverageReport coverage;                          // the mapping run's positions
  std::vector<std::string> verdicts;                // one line per landmark (Verdict::Line)
  double seconds = 0;
  long peak_rss_mb = 0;  // peak resident memory of the process, MiB
  // What `slowmark map` prints: the model, each estimator, the verdicts and the coverage.
  std::string BriefReport(const std::string& out) const;
};

// Coverage alone, in seconds, before an hour of training (`map --coverage-only`): the mapping
// run's truth positions against its lawn (core/lawn.h). Writes coverage.json and coverage.png
// into the folder `out` (atomic; replaced when options.overwrite).
CoverageReport MapCoverageOnly(const Recording& mapping, const MapOptions& options, const std::filesystem::path& out);

// Fourier-SFA mapping. Throws Error (and leaves no model folder) on a recording without truth.
MapReport MapFourierSfa(const Recording& mapping, const MapOptions& options, const std::filesystem::path& out);

// Landmark-SFA mapping: detects the landmarks of landmarks.json in the mapping recording with
// the detector, extracts their views, trains one estimator per landmark and copies the
// detector into the model. Throws Error (no model folder left) on a recording without truth,
// a detector for another camera, or a landmark that is (almost) never detected (unless
// options.drop_undetected, then only when no landmark is left).
MapReport MapLandmarkSfa(const Recording& mapping, const std::filesystem::path& landmarks_json,
                         const std::filesystem::path& detector_dir, const MapOptions& options,
                         const std::filesystem::path& out);

// Calls f(index, image) for every frame, loading and processing in parallel batches.
void ForEachImageBatch(const Recording& recording, int batch,
                       const std::function<void(size_t first, const std::vector<cv::Mat>& images)>& f,
                       const std::string& label);

// Fourier features of every frame of a recording (one row each).
RowMatrix RecordingFourierFeatures(const Recording& recording, const sfa::FourierOptions& options, int batch);

// Peak resident memory of this process, MiB (from /proc/self/status).
long PeakRssMb();

}  // namespace slowmark
