// The landmark detector's types (landmarks/detector.h, ICIAP 2022 §3.1; docs/design.md §5, §6):
// its options (DetectorOptions, landmarks/detector_options.h), one landmark's trained model (LandmarkModel: the
// linear template on HOG + colour cells, its calibrated threshold, box sizes, row prior and
// validation figures) and a detection (LandmarkDetection). Units: pixels of the camera's image,
// cells of the HOG map (landmarks/hog.h). Include landmarks/detector.h to use the detector.
#pragma once

#include <string>
#include <vector>

#include "core/geometry.h"
#include "landmarks/detector_options.h"

namespace slowmark {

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
