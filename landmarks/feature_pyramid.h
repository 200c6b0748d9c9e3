// The landmark detector's image pyramid (ICIAP 2022 §3.1; landmarks/detector.h, "Detection"):
// per scale one resampling of the image and one HOG pass (landmarks/hog.h), giving a level per
// horizontal stretch, each a map of cells with the 31 HOG values and, with options.pyramid.colour, 3
// colour values. Only the rows the models' row priors allow are computed, in whole cells of the
// whole image's grid, so a window's features do not depend on which other rows were computed.
// Units: "original px" are pixels of the image given; a level's cell covers cell_x × cell_y of
// them. Internal to the detector (detector.cpp, box_refinement.cpp, model_trainer.cpp).
#pragma once

#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "landmarks/detector_model.h"
#include "landmarks/hog.h"

namespace slowmark::detector {

// Colour per cell (kColourDims channels after the 31 HOG ones): the mean colour of the cell's
// pixels as chromaticity b = B / S, r = R / S (S = B + G + R + 3) and brightness: S / (S + the
// mean S of the row's cells within ±4 cell heights) with options.pyramid.relative_brightness, else S / 768.
constexpr int kColourDims = 3;

// Floats per cell: kHogDims, plus kColourDims with options.pyramid.colour.
int CellDims(const DetectorOptions& o);

// One pyramid level: the image resized so that one cell of `cell` level px high covers
// cell_y original px, its HOG map (plus colour) with cells cell_x original px wide, and the
// map extended by wrapped columns (panoramas) so every window is contiguous in memory.
// Scales below 1 use cells of half the side on a smaller resize instead of upsampling the
// image (4× fewer pixels at scale 0.5). A stretched level (stretch k > 1) has cells k times
// narrower than high: a box k times narrower than the template (an oblique view) fills the
// template there.
struct Level {
  double scale = 1;       // nominal: one cell is cell · scale original px high
  double stretch = 1;     // cell height / cell width (in original px)
  double cell_x = 1, cell_y = 1;  // original px per cell
  double y0 = 0;          // original row of the level's first pixel row (the level covers a row band)
  HogMap map;             // HOG (+ colour) per cell, stride CellDims; ext_cols − cols wrapped columns
  int rows() const { return map.rows; }
  int cols() const { return map.cols; }
  const float* At(int r, int c) const { return map.At(r, c); }
};

// The cell side used at `scale` for option cell `cell`: half of it below scale 1 (when even).
int LevelCell(double scale, int cell);

// Fills levels[i] (buffers reused) with the level of the image at `scale` and horizontal
// stretch stretches[i], from one resampling and one gradient pass, on the level rows that cover
// original rows [y0, y1) (all when y1 <= y0), in whole cells. The level's rows and its cell
// grid are those of the whole image's level, whatever the band: a window's features do not
// depend on which other models' rows the pyramid covers. `wrap`: a panorama (maps extended by
// max_tw − 1 wrapped columns, max_tw the widest template in cells).
void MakeLevels(const cv::Mat& full, double scale, const std::vector<double>& stretches, const DetectorOptions& o,
                bool wrap, int max_tw, Level* levels, int y0 = 0, int y1 = 0);

// Which stretches a pyramid has: every one of the options (training: positives, mining) or
// only those up to max_search_stretch (detection and calibration).
enum class LevelSet { kTraining, kSearch };

// The stretches at `scale`: 1, and the others at every stretch_scale_every-th scale of the
// pyramid's grid (min_level_scale · scale_step^i).
// A stretch k is also skipped where its cells would be narrower than min_stretched_cell
// original px (finer than the image resolves).
std::vector<double> StretchesAt(double scale, const DetectorOptions& o, LevelSet set);

// The smallest of options.positives.augment_scales, and 1 (the far views the pyramid must reach).
double SmallestAugment(const DetectorOptions& o);

// Whether model m searches the level at `scale` (its template height within its box heights'
// range, widened by the scale factors and half a step).
bool ModelUsesScale(const LandmarkModel& m, double scale, const DetectorOptions& o);

// Row prior (a camera at a fixed height): a box of height h has its centre near row
// a + b·h, within tolerance + frac·h. Returns the allowed centre rows [lo, hi].
std::pair<double, double> CentreRange(const LandmarkModel& m, double h, const DetectorOptions& o, int image_rows);

// Original rows a level at `scale` needs for model m (window rows plus 2 cells of context),
// clamped to the image; empty (first >= second) when no window fits.
std::pair<int, int> RowBand(const LandmarkModel& m, double scale, const DetectorOptions& o, int image_rows);

// The pyramid's scales for the models: min_level_scale · scale_step^i steps covering every
// model's box heights (with the scale factors and augment scales) up to the image height.
std::vector<double> ScalesFor(const std::vector<LandmarkModel>& models, const DetectorOptions& o, int image_height);

struct Pyramid {
  std::vector<Level> levels;
};

// One level per scale that some model uses, covering the union of the models' row bands.
// Fills `p`, reusing its buffers (no fresh pages per frame when p is kept between frames).
void MakePyramid(const cv::Mat& image, const std::vector<double>& scales, const DetectorOptions& o, bool wrap,
                 const std::vector<const LandmarkModel*>& models, LevelSet set, Pyramid& p);

}  // namespace slowmark::detector
