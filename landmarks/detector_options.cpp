#include "landmarks/detector_options.h"

#include "core/limits.h"
#include "core/options.h"

namespace slowmark {

namespace {

// Each value of `values` in (lo, hi), named `field` of `owner`.
void CheckEachInOpen(const std::vector<double>& values, double lo, double hi, const char* owner, const char* field,
                     const char* requirement) {
  for (double v : values) CheckOption(v > lo && v < hi, owner, field, requirement, v);
}

}  // namespace

void PyramidOptions::Check() const {
  const char* kOwner = "DetectorOptions.pyramid";
  CheckOption(cell >= 2 && cell <= 16, kOwner, "cell", "must be 2..16 px", cell);
  CheckOption(scale_step > 1.01 && scale_step <= 2, kOwner, "scale_step", "must be in (1.01, 2]", scale_step);
  CheckOption(min_scale_factor > 0 && min_scale_factor <= 1, kOwner, "min_scale_factor", "must be in (0, 1]",
              min_scale_factor);
  CheckOption(max_scale_factor >= 1, kOwner, "max_scale_factor", "must be >= 1", max_scale_factor);
  CheckOption(min_level_scale >= 0.25, kOwner, "min_level_scale", "must be >= 0.25", min_level_scale);
  CheckOption(!stretch.empty() && stretch[0] == 1, kOwner, "stretch", "must start with 1",
              stretch.empty() ? 0.0 : stretch[0]);
  for (size_t i = 1; i < stretch.size(); ++i)
    CheckOption(stretch[i] > stretch[i - 1] && stretch[i] <= 8, kOwner, "stretch", "must increase, each <= 8",
                stretch[i]);
  CheckOption(max_search_stretch >= 1, kOwner, "max_search_stretch", "must be >= 1", max_search_stretch);
  CheckOption(stretch_scale_every >= 1, kOwner, "stretch_scale_every", "must be >= 1", stretch_scale_every);
  CheckOption(min_stretched_cell > 0, kOwner, "min_stretched_cell", "must be > 0 px", min_stretched_cell);
}

void TemplateOptions::Check() const {
  const char* kOwner = "DetectorOptions.template";
  CheckOption(min_cells >= 9 && min_cells <= 4096, kOwner, "min_cells", "must be 9..4096", min_cells);
  CheckOption(max_cells >= min_cells && max_cells <= 4096, kOwner, "max_cells", "must be min_cells..4096", max_cells);
  CheckOption(cell_px >= 1, kOwner, "cell_px", "must be >= 1 px", cell_px);
  CheckOption(min_side >= 2, kOwner, "min_side", "must be >= 2", min_side);
}

void ContextOptions::Check() const {
  const char* kOwner = "DetectorOptions.context";
  CheckOption(!factors.empty(), kOwner, "factors", "must have at least one", 0);
  for (size_t i = 0; i < factors.size(); ++i)
    CheckOption(factors[i] >= 1 && factors[i] <= 3 && (i == 0 || factors[i] > factors[i - 1]), kOwner, "factors",
                "must increase, each in [1, 3]", factors[i]);
  CheckOption(widths.empty() || widths.size() == factors.size(), kOwner, "widths",
              "must be empty or have one per factor", double(widths.size()));
  for (double w : widths) CheckOption(w >= 1 && w <= 3, kOwner, "widths", "must each be in [1, 3]", w);
  CheckOption(above_camera == 0 || (above_camera >= 1 && above_camera <= 3), kOwner, "above_camera",
              "must be 0 (off) or in [1, 3]", above_camera);
  CheckEachInOpen(far_validation_scales, 0.1, 1, kOwner, "far_validation_scales", "must be in (0.1, 1)");
}

void RefinementOptions::Check() const {
  CheckOption(steps >= 0 && steps <= 8, "DetectorOptions.refinement", "steps", "must be 0..8", steps);
}

void RowPriorOptions::Check() const {
  const char* kOwner = "DetectorOptions.row_prior";
  CheckOption(min_tolerance > 0, kOwner, "min_tolerance", "must be > 0 px", min_tolerance);
  CheckOption(tolerance_fraction >= 0, kOwner, "tolerance_fraction", "must be >= 0", tolerance_fraction);
}

void PositiveOptions::Check() const {
  const char* kOwner = "DetectorOptions.positives";
  CheckOption(max_frames >= 5 && max_frames <= kMaxFrames, kOwner, "max_frames", "must be 5..1000000", max_frames);
  CheckEachInOpen(augment_scales, 0.1, 1, kOwner, "augment_scales", "must be in (0.1, 1)");
  CheckOption(occluded >= 0 && occluded <= 16, kOwner, "occluded", "must be 0..16", occluded);
}

void MiningOptions::Check() const {
  const char* kOwner = "DetectorOptions.mining";
  CheckOption(random_negatives >= 1 && random_negatives <= 10000, kOwner, "random_negatives", "must be 1..10000",
              random_negatives);
  CheckOption(hard_rounds >= 0 && hard_rounds <= 1000, kOwner, "hard_rounds", "must be 0..1000", hard_rounds);
  CheckOption(hard_per_frame >= 1 && hard_per_frame <= 10000, kOwner, "hard_per_frame", "must be 1..10000",
              hard_per_frame);
  CheckOption(frames >= 1 && frames <= kMaxFrames, kOwner, "frames", "must be 1..1000000", frames);
  CheckOption(negative_iou > 0 && negative_iou < 0.5, kOwner, "negative_iou", "must be in (0, 0.5)", negative_iou);
}

void CalibrationOptions::Check() const {
  const char* kOwner = "DetectorOptions.calibration";
  CheckOption(validation_every >= 2 && validation_every <= kMaxFrames, kOwner, "validation_every",
              "must be 2..1000000", validation_every);
  CheckOption(threshold_quantile > 0 && threshold_quantile <= 1, kOwner, "threshold_quantile", "must be in (0, 1]",
              threshold_quantile);
  CheckOption(frames >= 0 && frames <= kMaxFrames, kOwner, "frames", "must be 0..1000000", frames);
}

void DetectorOptions::Check() const {
  pyramid.Check();
  template_size.Check();
  context.Check();
  refinement.Check();
  row_prior.Check();
  positives.Check();
  mining.Check();
  calibration.Check();
  anchor_boards.Check();
  svm.Check();
  CheckOption(threads >= 0 && threads <= kMaxThreads, "DetectorOptions", "threads", "must be 0..1024", threads);
}

}  // namespace slowmark
