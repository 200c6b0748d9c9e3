#include "landmarks/detector_model.h"

#include "core/limits.h"
#include "core/options.h"

namespace slowmark {

void DetectorOptions::Check() const {
  CheckOption(cell >= 2 && cell <= 16, "DetectorOptions", "cell", "must be 2..16 px", cell);
  CheckOption(template_cells >= 9 && template_cells <= 4096, "DetectorOptions", "template_cells",
              "must be 9..4096", template_cells);
  CheckOption(max_template_cells >= template_cells, "DetectorOptions", "max_template_cells",
              "must be >= template_cells", max_template_cells);
  CheckOption(template_cell_px >= 1, "DetectorOptions", "template_cell_px", "must be >= 1 px", template_cell_px);
  CheckOption(min_template_side >= 2, "DetectorOptions", "min_template_side", "must be >= 2", min_template_side);
  CheckOption(scale_step > 1.01 && scale_step <= 2, "DetectorOptions", "scale_step",
              "must be in (1.01, 2]", scale_step);
  CheckOption(min_scale_factor > 0 && min_scale_factor <= 1, "DetectorOptions", "min_scale_factor", "must be in (0, 1]",
              min_scale_factor);
  CheckOption(max_scale_factor >= 1, "DetectorOptions", "max_scale_factor", "must be >= 1", max_scale_factor);
  CheckOption(min_level_scale >= 0.25, "DetectorOptions", "min_level_scale", "must be >= 0.25", min_level_scale);
  for (double a : augment_scales)
    CheckOption(a > 0.1 && a < 1, "DetectorOptions", "augment_scales", "must be in (0.1, 1)", a);
  CheckOption(min_stretched_cell > 0, "DetectorOptions", "min_stretched_cell", "must be > 0 px", min_stretched_cell);
  CheckOption(stretch_scale_every >= 1, "DetectorOptions", "stretch_scale_every", "must be >= 1",
              stretch_scale_every);
  CheckOption(!stretch.empty() && stretch[0] == 1, "DetectorOptions", "stretch", "must start with 1",
              stretch.empty() ? 0.0 : stretch[0]);
  for (size_t i = 1; i < stretch.size(); ++i)
    CheckOption(stretch[i] > stretch[i - 1] && stretch[i] <= 8, "DetectorOptions", "stretch",
                "must increase, each <= 8", stretch[i]);
  CheckOption(max_search_stretch >= 1, "DetectorOptions", "max_search_stretch", "must be >= 1", max_search_stretch);
  CheckOption(!contexts.empty(), "DetectorOptions", "contexts", "must have at least one", 0);
  for (size_t i = 0; i < contexts.size(); ++i)
    CheckOption(contexts[i] >= 1 && contexts[i] <= 3 && (i == 0 || contexts[i] > contexts[i - 1]), "DetectorOptions",
                "contexts", "must increase, each in [1, 3]", contexts[i]);
  CheckOption(context_above_camera == 0 || (context_above_camera >= 1 && context_above_camera <= 3), "DetectorOptions",
              "context_above_camera", "must be 0 (off) or in [1, 3]", context_above_camera);
  CheckOption(context_widths.empty() || context_widths.size() == contexts.size(), "DetectorOptions", "context_widths",
              "must be empty or have one per context", double(context_widths.size()));
  for (double w : context_widths)
    CheckOption(w >= 1 && w <= 3, "DetectorOptions", "context_widths", "must each be in [1, 3]", w);
  for (double f : far_validation_scales)
    CheckOption(f > 0.1 && f < 1, "DetectorOptions", "far_validation_scales", "must be in (0.1, 1)", f);
  CheckOption(refine_steps >= 0 && refine_steps <= 8, "DetectorOptions", "refine_steps", "must be 0..8", refine_steps);
  CheckOption(calibration_frames >= 0 && calibration_frames <= kMaxFrames, "DetectorOptions", "calibration_frames",
              "must be 0..1000000", calibration_frames);
  CheckOption(max_positive_frames >= 5 && max_positive_frames <= kMaxFrames, "DetectorOptions", "max_positive_frames",
              "must be 5..1000000", max_positive_frames);
  CheckOption(occluded_positives >= 0 && occluded_positives <= 16, "DetectorOptions", "occluded_positives",
              "must be 0..16", occluded_positives);
  CheckOption(random_negatives >= 1 && random_negatives <= 10000, "DetectorOptions", "random_negatives",
              "must be 1..10000", random_negatives);
  CheckOption(hard_rounds >= 0 && hard_rounds <= 1000, "DetectorOptions", "hard_rounds",
              "must be 0..1000", hard_rounds);
  CheckOption(hard_per_frame >= 1 && hard_per_frame <= 10000, "DetectorOptions", "hard_per_frame",
              "must be 1..10000", hard_per_frame);
  CheckOption(mining_frames >= 1 && mining_frames <= kMaxFrames, "DetectorOptions", "mining_frames",
              "must be 1..1000000", mining_frames);
  CheckOption(negative_iou > 0 && negative_iou < 0.5, "DetectorOptions", "negative_iou", "must be in (0, 0.5)",
              negative_iou);
  CheckOption(validation_every >= 2 && validation_every <= kMaxFrames, "DetectorOptions", "validation_every",
              "must be 2..1000000", validation_every);
  CheckOption(threshold_quantile > 0 && threshold_quantile <= 1, "DetectorOptions", "threshold_quantile",
              "must be in (0, 1]", threshold_quantile);
  CheckOption(prior_min_tolerance > 0, "DetectorOptions", "prior_min_tolerance", "must be > 0 px", prior_min_tolerance);
  CheckOption(prior_tolerance_fraction >= 0, "DetectorOptions", "prior_tolerance_fraction", "must be >= 0",
              prior_tolerance_fraction);
  CheckOption(threads >= 0 && threads <= kMaxThreads, "DetectorOptions", "threads", "must be 0..1024", threads);
  svm.Check();
  anchor_boards.Check();
}

}  // namespace slowmark
