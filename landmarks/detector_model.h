// The landmark detector's types (landmarks/detector.h, ICIAP 2022 §3.1; docs/design.md §5, §6):
// its options (DetectorOptions, with Check()), one landmark's trained model (LandmarkModel: the
// linear template on HOG + colour cells, its calibrated threshold, box sizes, row prior and
// validation figures) and a detection (LandmarkDetection). Units: pixels of the camera's image,
// cells of the HOG map (landmarks/hog.h). Include landmarks/detector.h to use the detector.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/option_fields.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/linear_svm.h"

namespace slowmark {

struct DetectorOptions {
  int cell = 4;                       // HOG cell side, px
  int template_cells = 30;            // least template area, cells (the aspect follows the median label); max 4096
  int max_template_cells = 48;        // largest: a landmark's template has as many cells of template_cell_px as the
                                      // lower quartile of its training boxes covers, within [template_cells, this]
                                      // (= template_cells: every landmark has template_cells)
  double template_cell_px = 6;        // px: the side of a template cell at the lower quartile of the training boxes
  int min_template_side = 3;          // cells
  double scale_step = 1.1892;         // pyramid step (2^(1/4))
  double min_scale_factor = 0.7;      // search boxes down to this × the smallest training box
  double max_scale_factor = 2.5;      // and up to this × the largest (1.5 before 2026-12-17: close views of the
                                      // test runs are up to 2.3× the mapping run's largest labels)
  double min_level_scale = 0.5;       // smallest level scale (a cell covers cell · scale px; below 1 half-side
                                      // cells on a smaller resize, below 0.5 the image is upsampled)
  std::vector<double> augment_scales = {0.2, 0.3, 0.45, 0.65};  // extra positives from the frame scaled by these
                                                               // (< 1; 0.2 added 2026-12-17: far views)
  std::vector<double> stretch = {1, 1.8, 3.2, 5.6};  // horizontal stretches (>= 1, first 1): boxes this many
                                                     // times narrower than the template (oblique views); positives
                                                     // also from the frame compressed horizontally by each
  double max_search_stretch = 3.2;    // stretches above this shape training only (positives' level, compressed
                                      // copies, mined negatives) and are not searched at detection (speed)
  // Context: the template covers the label grown by a factor about its centre (the frame and
  // wall around a small window tell it apart from far away). Each landmark is trained with every
  // candidate and keeps the one with the best far validation score (LandmarkModel::far_score);
  // detected boxes are shrunk back by it.
  std::vector<double> contexts = {1.25};  // increasing, each in [1, 3] (one: no choice; several: see far_score)
  std::vector<double> context_widths;     // the width's factor for each candidate (empty: the same as its
                                          // height's; else one per context, each in [1, 3])
  double context_above_camera = 0;        // > 0: the context (height and width) of a landmark wholly above the
                                          // camera's height (a window, seen against its wall), instead of
                                          // `contexts` (0: `contexts` for all; 1.5 helps sim18's window, not the
                                          // demo garden's: docs/results/HISTORY.md, 2026-12-18)
  std::vector<double> far_validation_scales = {0.3, 0.45};  // held-out frames also scaled by these (far views)
  int refine_steps = 2;               // box refinement around the best window: fractional scale and stretch steps
                                      // each side (0 = the pyramid level's box as found)
  bool refine_subcell = true;         // the refined box moved and resized to the peak of a parabola through its score
                                      // and its neighbours' (column, row, scale, stretch; false before 2026-12-18)
  int stretch_scale_every = 2;        // stretches > 1 only at every n-th pyramid scale (speed)
  double min_stretched_cell = 1.0;    // px: no stretch whose cells would be narrower than this (original px)
  bool row_prior = true;              // search only rows where a box of that height occurs (fixed camera height)
  bool colour = true;                 // 3 colour channels per cell after the 31 HOG ones (chromaticity, brightness)
  bool relative_brightness = true;    // colour's brightness against the cell's row neighbours (within ±4 cell heights):
                                      // S / (S + their mean), not S / 768: the level of the light drops out (issue 22 §3)
  double prior_min_tolerance = 6;     // px: least allowed deviation of a box centre from the prior row
  double prior_tolerance_fraction = 0.3;  // plus this × the box height
  int max_positive_frames = 300;      // labelled frames used per landmark (evenly subsampled); max 1000000
  int occluded_positives = 2;         // per training frame of a landmark reaching below the camera's height:
                                      // copies with part of the label hidden (a band across it or its lower part)
                                      // behind a patch of the scene, each also at one far scale (0 before 2026-12-18)
  int random_negatives = 8;           // random negatives per training frame (max 10000)
  int hard_rounds = 4;                // hard negative mining rounds (max 1000)
  int hard_per_frame = 6;             // hard negatives added per scanned frame and round (max 10000)
  int mining_frames = 150;            // training frames scanned per round (max 1000000)
  double negative_iou = 0.3;          // windows below this IoU with the label are negatives
  int validation_every = 5;           // every k-th labelled frame is held out for calibration (max 1000000)
  double threshold_quantile = 0.99;   // of the validation frames' best false-window score (0.97 finds more
                                      // views on the bench but localizes worse: docs/results/HISTORY.md, 2026-12-18)
  int calibration_frames = 300;       // calibration set: the validation frames plus labelled frames not
                                      // taken for training (evenly spread), up to this many in all (max 1000000)
  AnchorBoardOptions anchor_boards;   // the anchors' boards hidden in the training frames (landmarks/anchor_boards.h)
  LinearSvmOptions svm;               // the SVM solver
  std::uint64_t random_seed = 1;      // negative sampling
  int threads = 0;                    // worker threads (0 = all hardware threads); max 1024
  void Check() const;
};

// Every field of DetectorOptions that shapes a model, once, by its name in model.json's "options"
// (landmarks/detector_io.cpp writes and reads them through this list; core/options.h). `threads`
// is how a run uses the machine, not part of the model, and is not stored.
template <typename O, typename F, ForOptions<O, DetectorOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("cell", o.cell);
  f("template_cells", o.template_cells);
  f("max_template_cells", o.max_template_cells);
  f("template_cell_px", o.template_cell_px);
  f("min_template_side", o.min_template_side);
  f("scale_step", o.scale_step);
  f("min_scale_factor", o.min_scale_factor);
  f("max_scale_factor", o.max_scale_factor);
  f("min_level_scale", o.min_level_scale);
  f("augment_scales", o.augment_scales);
  f("stretch", o.stretch);
  f("max_search_stretch", o.max_search_stretch);
  f("contexts", o.contexts);
  f("context_widths", o.context_widths);
  f("context_above_camera", o.context_above_camera);
  f("far_validation_scales", o.far_validation_scales);
  f("refine_steps", o.refine_steps);
  f("refine_subcell", o.refine_subcell);
  f("stretch_scale_every", o.stretch_scale_every);
  f("min_stretched_cell", o.min_stretched_cell);
  f("row_prior", o.row_prior);
  f("colour", o.colour);
  f("relative_brightness", o.relative_brightness);
  f("prior_min_tolerance", o.prior_min_tolerance);
  f("prior_tolerance_fraction", o.prior_tolerance_fraction);
  f("max_positive_frames", o.max_positive_frames);
  f("occluded_positives", o.occluded_positives);
  f("random_negatives", o.random_negatives);
  f("hard_rounds", o.hard_rounds);
  f("hard_per_frame", o.hard_per_frame);
  f("mining_frames", o.mining_frames);
  f("negative_iou", o.negative_iou);
  f("validation_every", o.validation_every);
  f("threshold_quantile", o.threshold_quantile);
  f("calibration_frames", o.calibration_frames);
  f("anchor_boards", o.anchor_boards);
  f("svm", o.svm);
  f("random_seed", o.random_seed);
}

struct LandmarkDetection {
  int landmark = 0;
  Box box;             // pixels; on a panorama x in [0, width)
  double score = 0;    // SVM score
  bool accepted = false;  // score >= the landmark's threshold
};

struct LandmarkModel {
  int id = 0;
  std::string name;
  int cells_w = 0, cells_h = 0;   // template, cells
  std::vector<float> weights;     // cells_h × cells_w × kHogDims
  float bias = 0;
  double threshold = 0;           // calibrated acceptance threshold on the score
  double min_box_h = 0, max_box_h = 0;  // training label heights, px
  double max_box_w = 0;           // largest training label width, px (views)
  double view_w = 0, view_h = 0;  // view box: the largest training box size (ICIAP §3.3)
  double context = 1;             // the template's box = the landmark's grown by this in height (min/max_box_h
  double context_width = 1;       // too) and by this in width
  // Row prior: a box of height h (px) has its centre at row prior_a + prior_b·h, within
  // prior_tolerance + prior_tolerance_fraction·h px (fitted robustly to the training labels).
  double prior_a = 0, prior_b = 0, prior_tolerance = 0;
  // Validation (held-out labelled frames) at the threshold.
  long validation_frames = 0;
  double validation_recall = 0, validation_precision = 0;
  // Over the held-out frames and their copies at far_validation_scales: the share where the best
  // box is accepted and meets the label at IoU >= 0.5, and the mean margin (score − threshold)
  // / (threshold − the false scores' median), clamped to [−1, 1], −1 where the box misses: the
  // score the context is chosen by (unlike the recall it does not saturate at 1 on a few frames).
  double far_recall = 0, far_score = 0;
  long positives = 0, negatives = 0;
};

}  // namespace slowmark
