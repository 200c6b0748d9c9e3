// Box refinement of the landmark detector (refine_steps, refine_subcell; landmarks/detector.h,
// "Box refinement"; ICIAP 2022 §3.1's detector, made to sub-cell accuracy here).
//
// The pyramid's levels are a grid (scale steps of scale_step, stretches of `stretch`, stretched
// levels at every stretch_scale_every-th scale), and a box between two levels is found at the
// nearer one, up to ~20 % off in height and ~35 % in width: enough to fall below IoU 0.5 on a
// small or oblique landmark. The best window is searched again on a crop around it, at scales
// and stretches between and around its level's (refine_steps fractional steps each side,
// stretches up to the largest trained one), and its box is replaced by the best-scoring window
// there that overlaps it (IoU >= negative_iou). With refine_subcell that window's box then
// goes to the peak of a parabola through its score and its neighbours' (column, row, scale
// step, stretch step). The score stays the pyramid's: the thresholds are calibrated on it.
// Boxes are template boxes (with context) in image px; internal to the detector.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry.h"
#include "landmarks/detector_model.h"
#include "landmarks/window_search.h"

namespace slowmark::detector {

// The refinement's stretches around `stretch`: 2n + 1 points a factor kRefineStretchSpan (1.8)
// each side, clamped to [1, the largest of options.pyramid.stretch], without repeats, increasing.
std::vector<double> RefineStretches(double stretch, int n, const DetectorOptions& o);

// The peak of the parabola through (-1, lo), (0, mid), (1, hi), within [-0.5, 0.5] (0 unless
// mid is a strict local maximum's neighbourhood: concave).
double ParabolaPeak(double lo, double mid, double hi);

// The refined box of model m's best window `best` in `image` (the box as found when
// refine_steps is 0, nothing was found, or the crop is too small). pano_width > 0: a panorama.
Box RefineBox(const LandmarkModel& m, const cv::Mat& image, const Best& best, const DetectorOptions& o,
              double pano_width);

}  // namespace slowmark::detector
