// The landmark detector (ICIAP 2022 §3.1: "The final step uses the generated labeled data and
// trains a detector to recognize new landmarks"; docs/design.md §5): one linear SVM per landmark
// on HOG windows (landmarks/hog.h), trained from labels.csv with hard negative mining.
//
// Detection: an image pyramid (step scale_step) covers every landmark's box sizes from
// min_scale_factor × its smallest training box to max_scale_factor × its largest. Each level's
// HOG map is computed once and scanned by every landmark's template (cells_w × cells_h cells,
// aspect from the median training box); on a panorama the windows wrap around the seam, so a
// landmark crossing it is found whole. The result is one best box per landmark per frame with
// its SVM score; it is accepted when the score reaches the landmark's calibrated threshold.
// Row prior (row_prior): the camera rides at a fixed height, so a landmark's box centre row is
// close to a + b·(box height) (a: the horizon, b: the landmark's height over the camera in box
// heights); a and b are fitted robustly to the training labels, and each level only computes
// HOG on, and scans, the rows where some model's windows of that size may lie. Levels down to
// min_level_scale (below 1) search boxes of 12-24 px.
// Scoring: each row of windows directly on the level's feature map (landmarks/window_scores.h).
// Features per cell: the 31 HOG values and, with `colour`, 3 colour values (kHogDims + 3).
// Levels below scale 1 use half-side cells on a smaller resize (never an upsampled image at
// scale >= 0.5). Stretched levels (`stretch` k > 1): cells k times narrower than high, so a
// box k times narrower than the template (an oblique view) is found with its narrow width.
// Stretches above max_search_stretch (default: 5.6 of {1, 1.8, 3.2, 5.6}) take part in training
// only: a label that narrow gets its positive at that stretch (or none where the level would
// be too fine) instead of a window mostly of background at 3.2, the frame compressed by it
// gives extra positives, and mining scans those levels too. Searching them costs ~25 % more
// time for ~1 point of recall on edge-on doors (docs/results/HISTORY.md, 2026-12-17).
//
// Box refinement (refine_steps): the best window is searched again on a crop around it at
// scales and stretches between the pyramid's levels; its box moves, its score does not. With
// refine_subcell the box then goes to the peak of a parabola through the best window's score and
// its neighbours' (a cell left and right, up and down, a scale step and a stretch step each
// side): the grid's position steps are a cell, 2-8 px, which on a 4-px far view alone costs
// IoU 0.5.
// Context (contexts, context_widths): the template covers the label grown about its centre
// (1.25 in height and width by default; the width may grow by its own factor); boxes are
// shrunk back. With several candidates each landmark keeps the one with the best far
// validation score (far_score). With context_above_camera > 0 a landmark wholly above the
// camera's height (from its labels' row prior: a window on a wall) gets that context instead:
// what surrounds it is its own wall or roof, while what surrounds a door or a gate near the
// ground changes with the furniture, bushes and lawn in front of it (off by default).
//
// Training frames are seen with the anchors' boards hidden (landmarks/anchor_boards.h), as the
// test runs, made without anchors, show them. Training, per landmark: labelled frames are split
// into training and validation frames (every k-th). Positives are the windows of the pyramid level and position closest to each
// label (exactly the features detection sees, at the stretch closest to the label's aspect),
// plus the same from copies of the frame scaled down by augment_scales (far-away views) and
// compressed horizontally by each stretch (oblique views); for a landmark whose lower edge lies
// below the camera's height (a door, a gate: what furniture, bushes and trunks hide from a low
// camera), also from copies with part of the label hidden behind a patch of the scene taken
// beside it (occluded_positives; a vertical band of 20-45 % of its width, or its lower
// 25-50 %), each also shrunk to one far scale. Negatives start as random windows with IoU <
// negative_iou against the label; then `hard_rounds` rounds each scan training frames, add
// the highest-scoring windows that miss the label, and retrain. Negatives are only taken in
// frames where the label is known: other frames may show the landmark without a label.
// Calibration: on the validation frames (the held-out ones, plus labelled frames not taken for
// training up to calibration_frames in all), searched as detection searches them, the per-frame
// best score among windows that miss the label estimates the best score in a frame where the
// landmark cannot be found; the threshold is its `threshold_quantile` quantile, so about
// (1 − quantile) of such frames give a false detection. Validation recall and precision at that
// threshold go in the model.
//
// Model folder (docs/design.md §4): model.json (format "slowmark-landmark-detector", version
// kDetectorFormatVersion below,
// the options, per landmark its template, threshold, box sizes, row prior, validation figures, and the
// byte size and FNV-1a-64 checksum of weights.bin) + weights.bin (core/typed_arrays.h typed arrays:
// per landmark "w<id>" f32 cells_h × cells_w × dims and "b<id>" f32 1; dims = 31 HOG + 3 colour
// when options.pyramid.colour). Saved atomically. Version 3 (colour, half cells below scale 1, typed
// arrays); older models are refused with a message to train again.
//
// Files, one concept each: detector_options.h (the options), detector_model.h (the model and
// detection types, included here), feature_pyramid.h (levels and the pyramid), window_search.h (scanning a level, the best
// window, context), box_refinement.h, row_prior.h, model_trainer.h (one landmark's model:
// positives, hard negative mining, calibration), detector_training.cpp (TrainDetector),
// detector_io.h (the model folder: Save, Load) and detector.cpp (DetectBest, Detect).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/detector_model.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"
#include "landmarks/linear_svm.h"

namespace slowmark {

// 4 (2026-12-21): model.json is sealed with its own checksum (core/checksum.h).
// 5 (2026-12-21): "options" holds every field of DetectorOptions' VisitFields list (svm's
// random_seed too) and each landmark its context, context_width, far_recall and far_score; older
// models are refused (train again) instead of filled in with the values they were trained with.
// 6 (2026-12-21): options.relative_brightness (the colour values' brightness against the cell's
// row); a version-5 model is refused (train again).
// 7 (2026-12-21): "options" nested by part (pyramid, template, context, refinement, row_prior,
// positives, mining, calibration; landmarks/detector_options.h); a version-6 model is refused.
inline constexpr int kDetectorFormatVersion = 7;

class LandmarkDetector {
 public:
  LandmarkDetector() = default;
  LandmarkDetector(DetectorOptions options, CameraModel camera, std::vector<LandmarkModel> models);

  const std::vector<LandmarkModel>& models() const { return models_; }
  const DetectorOptions& options() const { return options_; }
  const CameraModel& camera() const { return camera_; }
  const LandmarkModel& model(int landmark) const;  // throws Error for an unknown id

  // One best box per landmark (score may be below threshold: see `accepted`). The image must
  // have the camera's size (8-bit BGR or grey).
  std::vector<LandmarkDetection> DetectBest(const cv::Mat& image) const;
  // Only the accepted boxes.
  std::vector<LandmarkDetection> Detect(const cv::Mat& image) const;

  void Save(const std::filesystem::path& dir, bool overwrite = true) const;
  // Throws Error naming the file for a missing, malformed, truncated or tampered model.
  static LandmarkDetector Load(const std::filesystem::path& dir);

  // Internal, public for training and tests: the pyramid scales the models need.
  std::vector<double> LevelScales() const;

 private:
  DetectorOptions options_;
  CameraModel camera_;
  std::vector<LandmarkModel> models_;
};

struct TrainReport {
  std::vector<int> landmarks;
  std::vector<long> train_frames, validation_frames;
  struct ContextTried {
    double height = 1, width = 1, far_score = 0;
  };
  std::map<int, std::vector<ContextTried>> contexts_tried;  // per landmark, in the order of options.context.factors
  long board_frames = 0;  // training frames with anchor boards hidden
  double seconds = 0;
  // What `landmarks train` prints: each model (template, samples, threshold, validation, the
  // context kept and those tried), one verdict per landmark, and the hidden boards.
  std::string BriefReport(const LandmarkDetector& detector) const;
};

// A landmark's template area, cells: as many cells of template.cell_px px as the lower quartile
// of its training boxes (px², with context) covers, within [template.min_cells, template.max_cells].
// A small landmark keeps a coarse template, which still fits its far views; a large one gets a
// finer, more telling template (docs/results/HISTORY.md, 2026-12-18: on sim18 the gate's
// recall rose from 91.0 to 94.5 % at 48 cells instead of 30, the demo garden's door's from 93.9
// to 96.7 % at 44; at 4-px cells the demo garden's window got 42 cells and lost 13 points).
// Public for tests.
int TemplateCells(std::vector<double> box_areas, const DetectorOptions& options);

// Trains one model per landmark of `labels` (names from specs when given). With
// options.anchor_boards.hide, the anchors' boards are hidden in the training frames, placed
// from `anchors` (the recording's anchors.csv rows; may be empty) and from the labels through
// their specs (none without specs). Throws Error for an empty label set, labels naming frames
// the recording lacks, or a landmark with fewer than 5 labelled frames.
LandmarkDetector TrainDetector(const Recording& recording, const std::vector<LabelRow>& labels,
                               const std::vector<LandmarkSpec>& specs, const DetectorOptions& options,
                               TrainReport* report = nullptr, const std::vector<AnchorRow>& anchors = {});

}  // namespace slowmark
