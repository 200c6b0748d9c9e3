// `slowmark localize`: every frame of a test recording through a model folder -> estimates.
//
// Per frame and estimator one row: "landmark/<id>" for each landmark detected in the frame,
// "fused" (the robust combination of localize/fusion.h: weights 1 / the landmark's validation
// error as in ICIAP §3.3, confidence from each estimate's expected error) when at least one
// landmark was seen, "fourier-sfa" for the whole-panorama baseline; with
// options.filter also "filtered" (the temporal filter over the frames so far, online:
// localize/filtered_estimates.h), which uses the landmark or Fourier-SFA rows, the odometry
// and, when the model has a binary prior, its code likelihood.
#pragma once

#include <filesystem>
#include <vector>

#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/fusion.h"
#include "localize/landmark_geometry.h"
#include "localize/support.h"
#include "localize/temporal_filter.h"

namespace slowmark {

struct LocalizeOptions {
  int batch = 64;  // frames per batch (max 100000)
  // Use the model's binary-code prior (ICRA 2010): it writes "prior" rows, gates landmark
  // estimates farther than gate_radius from it, and fills frames where no landmark is seen.
  // With prior_votes it also joins the fused average, weight 1 / its spread (m, at least 0.1).
  bool prior = false;
  double gate_radius = 3.0;  // m
  bool prior_votes = true;
  SupportThresholds support;  // when a landmark estimate is low-confidence (localize/support.h)
  FusionOptions fusion;       // the robust combination (gate and prior fields are set from the above)
  // The fused row is also low-confidence when the landmarks' boxes disagree with a robot at
  // its position (localize/landmark_geometry.h; models mapped before 2026-12-25 have no geometry).
  GeometryCheckOptions geometry;
  bool filter = false;        // also write "filtered" rows (the temporal filter, issue 26)
  bool filter_binary = true;  // with filter: use the model's binary prior codes, where it has one
  TemporalFilterOptions temporal;  // the filter's options
  void Check() const;
};

// Throws Error when the model is damaged, of another version, or was trained on another camera.
std::vector<Estimate> Localize(const Recording& test, const std::filesystem::path& model, const LocalizeOptions& options = {});

}  // namespace slowmark
