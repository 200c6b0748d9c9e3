// The landmark detector's window search (ICIAP 2022 §3.1; landmarks/detector.h, "Detection" and
// "Context"): a model's template slid over a pyramid level's cells within the row prior, each
// row of windows scored directly on the level's feature map (landmarks/window_scores.h), and
// the best window of a model over a whole pyramid. Boxes are in original image px (x wrapped
// into [0, pano_width) on a panorama, pano_width > 0). A template's box is the landmark's box
// grown by the model's context (WithContext); detections are shrunk back (WithoutContext).
// Internal to the detector (detector.cpp, box_refinement.cpp, model_trainer.cpp).
#pragma once

#include <utility>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "landmarks/detector_model.h"
#include "landmarks/feature_pyramid.h"
#include "landmarks/window_scores.h"

namespace slowmark::detector {

// The box of model m's window at cell row r, column c of the level.
Box WindowBox(const LandmarkModel& m, const Level& level, int r, int c, double pano_width);

// Window rows [r0, r1) of model m at the level whose centres obey the row prior.
std::pair<int, int> WindowRows(const LandmarkModel& m, const Level& level, const DetectorOptions& o, int image_rows);

// Calls visit(r, c, score) for the windows of rows [r0, r1) and columns [0, cols) of model m
// at the level, one row of windows at a time (landmarks/window_scores.h).
template <typename Visit>
void ScanWindows(const LandmarkModel& m, const Level& level, int r0, int r1, int cols, Visit&& visit) {
  if (r1 <= r0 || cols <= 0) return;
  SLOWMARK_CHECK(m.weights.size() == size_t(m.cells_w) * m.cells_h * size_t(level.map.stride))
      << "model and level feature sizes differ";
  thread_local std::vector<float> scores;
  if (scores.size() < size_t(cols)) scores.resize(size_t(cols));
  const size_t row_stride = size_t(level.map.ext_cols) * level.map.stride;
  for (int r = r0; r < r1; ++r) {
    WindowScoresRow(m.weights.data(), m.cells_w, m.cells_h, level.map.stride, m.bias, level.At(r, 0), row_stride, cols,
                    scores.data());
    for (int c = 0; c < cols; ++c) visit(r, c, scores[size_t(c)]);
  }
}

// The same for every window of model m at the level within the row prior.
template <typename Visit>
void Scan(const LandmarkModel& m, const Level& level, bool wrap, const DetectorOptions& o, int image_rows,
          Visit&& visit) {
  const auto [r0, r1] = WindowRows(m, level, o, image_rows);
  ScanWindows(m, level, r0, r1, wrap ? level.cols() : level.cols() - m.cells_w + 1, visit);
}

// The features of model m's window at (r, c): cells_h rows of cells_w cells, CellDims each.
std::vector<float> Window(const LandmarkModel& m, const Level& level, int r, int c);

// A model's best window over a pyramid.
struct Best {
  double score = -1e30;
  Box box;
  bool found = false;
  double scale = 1, stretch = 1;  // the level the box was found at
};

// Best window of model m over a pyramid; `exclude` (IoU >= negative_iou) is skipped when given.
Best BestWindow(const LandmarkModel& m, const Pyramid& p, const DetectorOptions& o, double pano_width,
                int image_rows, const Box* exclude = nullptr);

// The box scaled about its centre by fw in width and fh in height (x wrapped on a panorama).
Box Scaled(const Box& b, double fw, double fh, double pano_width);

// A template's box (the label with the model's context) and back.
Box WithContext(const LandmarkModel& m, const Box& b, double pano_width);
Box WithoutContext(const LandmarkModel& m, const Box& b, double pano_width);

}  // namespace slowmark::detector
