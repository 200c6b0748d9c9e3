// The landmark detector's options (landmarks/detector.h, ICIAP 2022 §3.1; docs/design.md §6):
// DetectorOptions, grouped by the stage each part shapes, each part with its own Check() and
// VisitFields list (model.json's "options" stores them nested by these names; core/option_fields.h).
// Units: pixels of the camera's image, cells of the HOG map (landmarks/hog.h).
#pragma once

#include <cstdint>
#include <vector>

#include "core/option_fields.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/linear_svm.h"

namespace slowmark {

// The feature pyramid searched for every landmark (landmarks/feature_pyramid.h): HOG cells with
// colour values, at scales and horizontal stretches.
struct PyramidOptions {
  int cell = 4;                       // HOG cell side, px (2..16)
  bool colour = true;                 // 3 colour channels per cell after the 31 HOG ones (chromaticity, brightness)
  bool relative_brightness = true;    // colour's brightness against the cell's row neighbours (within ±4 cell heights):
                                      // S / (S + their mean), not S / 768: the level of the light drops out (issue 22 §3)
  double scale_step = 1.1892;         // pyramid step (2^(1/4)), in (1.01, 2]
  double min_scale_factor = 0.7;      // search boxes down to this × the smallest training box, in (0, 1]
  double max_scale_factor = 2.5;      // and up to this × the largest, >= 1 (close views of the test runs are up to
                                      // 2.3× the mapping run's largest labels)
  double min_level_scale = 0.5;       // smallest level scale (a cell covers cell · scale px; below 1 half-side
                                      // cells on a smaller resize, below 0.5 the image is upsampled), >= 0.25
  std::vector<double> stretch = {1, 1.8, 3.2, 5.6};  // horizontal stretches (increasing, first 1, each <= 8): boxes
                                                     // this many times narrower than the template (oblique views);
                                                     // positives also from the frame compressed by each
  double max_search_stretch = 3.2;    // stretches above this shape training only (positives' level, compressed
                                      // copies, mined negatives) and are not searched at detection (speed), >= 1
  int stretch_scale_every = 2;        // stretches > 1 only at every n-th pyramid scale (speed), >= 1
  double min_stretched_cell = 1.0;    // px: no stretch whose cells would be narrower than this (original px), > 0
  void Check() const;
};

template <typename O, typename F, ForOptions<O, PyramidOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("cell", o.cell);
  f("colour", o.colour);
  f("relative_brightness", o.relative_brightness);
  f("scale_step", o.scale_step);
  f("min_scale_factor", o.min_scale_factor);
  f("max_scale_factor", o.max_scale_factor);
  f("min_level_scale", o.min_level_scale);
  f("stretch", o.stretch);
  f("max_search_stretch", o.max_search_stretch);
  f("stretch_scale_every", o.stretch_scale_every);
  f("min_stretched_cell", o.min_stretched_cell);
}

// A landmark's template size: its aspect follows the median label, its area the labels' size.
struct TemplateOptions {
  int min_cells = 30;                 // least template area, cells (9..4096)
  int max_cells = 48;                 // largest (>= min_cells): a landmark's template has as many cells of cell_px
                                      // as the lower quartile of its training boxes covers, within [min_cells, this]
                                      // (= min_cells: every landmark has min_cells)
  double cell_px = 6;                 // px: the side of a template cell at the lower quartile of the training boxes
  int min_side = 3;                   // cells, >= 2
  void Check() const;
};

template <typename O, typename F, ForOptions<O, TemplateOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("min_cells", o.min_cells);
  f("max_cells", o.max_cells);
  f("cell_px", o.cell_px);
  f("min_side", o.min_side);
}

// Context: the template covers the label grown by a factor about its centre (the frame and wall
// around a small window tell it apart from far away). Each landmark is trained with every
// candidate and keeps the one with the best far validation score (LandmarkModel::far_score);
// detected boxes are shrunk back by it.
struct ContextOptions {
  std::vector<double> factors = {1.25};  // increasing, each in [1, 3] (one: no choice; several: see far_score)
  std::vector<double> widths;            // the width's factor for each candidate (empty: the same as its height's;
                                         // else one per factor, each in [1, 3])
  double above_camera = 0;               // > 0: the context (height and width) of a landmark wholly above the
                                         // camera's height (a window, seen against its wall), instead of `factors`
                                         // (0: `factors` for all; 1.5 helps sim18's window, not the demo garden's:
                                         // docs/results/HISTORY.md, 2026-12-18); else in [1, 3]
  std::vector<double> far_validation_scales = {0.3, 0.45};  // held-out frames also scaled by these (far views),
                                                            // each in (0.1, 1)
  void Check() const;
};

template <typename O, typename F, ForOptions<O, ContextOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("factors", o.factors);
  f("widths", o.widths);
  f("above_camera", o.above_camera);
  f("far_validation_scales", o.far_validation_scales);
}

// Box refinement around the best window (landmarks/box_refinement.h).
struct RefinementOptions {
  int steps = 2;                      // fractional scale and stretch steps each side, 0..8 (0 = the pyramid
                                      // level's box as found)
  bool subcell = true;                // the refined box moved and resized to the peak of a parabola through its
                                      // score and its neighbours' (column, row, scale, stretch)
  void Check() const;
};

template <typename O, typename F, ForOptions<O, RefinementOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("steps", o.steps);
  f("subcell", o.subcell);
}

// The row prior (landmarks/row_prior.h): with the camera at a fixed height, a box of height h has
// its centre near one row.
struct RowPriorOptions {
  bool enabled = true;                // search only rows where a box of that height occurs
  double min_tolerance = 6;           // px: least allowed deviation of a box centre from the prior row, > 0
  double tolerance_fraction = 0.3;    // plus this × the box height, >= 0
  void Check() const;
};

template <typename O, typename F, ForOptions<O, RowPriorOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("enabled", o.enabled);
  f("min_tolerance", o.min_tolerance);
  f("tolerance_fraction", o.tolerance_fraction);
}

// The positive examples: labelled frames, with far and partly hidden copies.
struct PositiveOptions {
  int max_frames = 300;               // labelled frames used per landmark (evenly subsampled), 5..1000000
  std::vector<double> augment_scales = {0.2, 0.3, 0.45, 0.65};  // extra positives from the frame scaled by these,
                                                               // each in (0.1, 1) (far views)
  int occluded = 2;                   // per training frame of a landmark reaching below the camera's height:
                                      // copies with part of the label hidden (a band across it or its lower part)
                                      // behind a patch of the scene, each also at one far scale (0..16)
  void Check() const;
};

template <typename O, typename F, ForOptions<O, PositiveOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("max_frames", o.max_frames);
  f("augment_scales", o.augment_scales);
  f("occluded", o.occluded);
}

// The negative examples: random windows, then rounds of hard negative mining.
struct MiningOptions {
  int random_negatives = 8;           // random negatives per training frame (1..10000)
  int hard_rounds = 4;                // hard negative mining rounds (0..1000)
  int hard_per_frame = 6;             // hard negatives added per scanned frame and round (1..10000)
  int frames = 150;                   // training frames scanned per round (1..1000000)
  double negative_iou = 0.3;          // windows below this IoU with the label are negatives, in (0, 0.5); also
                                      // the overlap that makes two detections one
  void Check() const;
};

template <typename O, typename F, ForOptions<O, MiningOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("random_negatives", o.random_negatives);
  f("hard_rounds", o.hard_rounds);
  f("hard_per_frame", o.hard_per_frame);
  f("frames", o.frames);
  f("negative_iou", o.negative_iou);
}

// The acceptance threshold, calibrated on held-out labelled frames.
struct CalibrationOptions {
  int validation_every = 5;           // every k-th labelled frame is held out for calibration (2..1000000)
  double threshold_quantile = 0.99;   // of the validation frames' best false-window score, in (0, 1] (0.97 finds
                                      // more views on the bench but localizes worse: docs/results/HISTORY.md,
                                      // 2026-12-18)
  int frames = 300;                   // calibration set: the validation frames plus labelled frames not taken for
                                      // training (evenly spread), up to this many in all (0..1000000)
  void Check() const;
};

template <typename O, typename F, ForOptions<O, CalibrationOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("validation_every", o.validation_every);
  f("threshold_quantile", o.threshold_quantile);
  f("frames", o.frames);
}

struct DetectorOptions {
  PyramidOptions pyramid;
  TemplateOptions template_size;
  ContextOptions context;
  RefinementOptions refinement;
  RowPriorOptions row_prior;
  PositiveOptions positives;
  MiningOptions mining;
  CalibrationOptions calibration;
  AnchorBoardOptions anchor_boards;   // the anchors' boards hidden in the training frames (landmarks/anchor_boards.h)
  LinearSvmOptions svm;               // the SVM solver
  std::uint64_t random_seed = 1;      // negative sampling
  int threads = 0;                    // worker threads (0 = all hardware threads); max 1024
  void Check() const;                 // every part's Check()
};

// Every field of DetectorOptions that shapes a model, once, by its name in model.json's "options"
// (landmarks/detector_io.cpp writes and reads them through this list). `threads` is how a run
// uses the machine, not part of the model, and is not stored.
template <typename O, typename F, ForOptions<O, DetectorOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("pyramid", o.pyramid);
  f("template", o.template_size);
  f("context", o.context);
  f("refinement", o.refinement);
  f("row_prior", o.row_prior);
  f("positives", o.positives);
  f("mining", o.mining);
  f("calibration", o.calibration);
  f("anchor_boards", o.anchor_boards);
  f("svm", o.svm);
  f("random_seed", o.random_seed);
}

}  // namespace slowmark
