// The landmark detector's row prior (DetectorOptions::row_prior; landmarks/detector.h, "Row
// prior"): the camera rides at a fixed height, so a landmark's box centre row is close to
// a + b·(box height), a the horizon row and b the landmark's height over the camera in box
// heights. Fitted robustly to a landmark's training labels. Units: image px. Internal to the
// detector (model_trainer.cpp, detector_training.cpp).
#pragma once

#include <vector>

#include "core/geometry.h"

namespace slowmark::detector {

// The row prior (DetectorOptions::row_prior): centre row = a + b · box height, fitted by least
// squares to the boxes, then again without the residuals beyond 3 robust sigmas; tolerance =
// max(min_tolerance, 3 sigma of the inliers).
struct RowPrior {
  double a = 0, b = 0, tolerance = 0;
};
RowPrior FitRowPrior(const std::vector<Box>& boxes, double min_tolerance);

// Whether a landmark's lower edge lies below the camera's height (the row prior's horizon row
// a), from the prior of its boxes grown by `context`: the label's bottom row a + (b +
// 1/(2·context))·h grows with the box height h. A low camera sees over furniture, bushes and
// low walls to what lies above it; what reaches below it (a door, a gate) gets partly hidden
// (occluded positives), and what lies wholly above it is seen against its own wall or roof
// (context_above_camera).
bool LabelReachesBelowCamera(double prior_b, double context);

}  // namespace slowmark::detector
