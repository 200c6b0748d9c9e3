// HOG feature maps for the landmark detector: Felzenszwalb's 31-dimensional variant of
// Dalal-Triggs HOG (18 contrast-sensitive + 9 contrast-insensitive orientation channels,
// each normalized by the four 2x2-cell blocks around the cell and truncated at 0.2, plus 4
// gradient-energy channels), computed once per pyramid level and shared by every landmark.
//
// Why hand-rolled rather than cv::HOGDescriptor: one feature map per level serves every
// landmark's sliding window (cv::HOGDescriptor recomputes per window size), and on a
// panorama the map wraps around the 360-degree seam: gradients and block normalization see
// the columns across the seam, and the map's columns are cyclic.
//
// Pixels: column i covers [i, i+1) (edge coordinates); cell (r, c) covers pixels
// [c·cell, (c+1)·cell) × [r·cell, (r+1)·cell). Gradients take, per pixel, the colour channel
// with the largest magnitude.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace slowmark {

inline constexpr int kHogDims = 31;

struct HogMap {
  int rows = 0, cols = 0;       // cells
  int stride = kHogDims;        // floats per cell: the kHogDims features, then the caller's own (e.g. colour)
  int ext_cols = 0;             // cells stored per row, >= cols: cells cols.. repeat cells 0.. (FillExtension)
  std::vector<float> data;      // rows × ext_cols × stride, row-major
  const float* At(int r, int c) const { return data.data() + (size_t(r) * ext_cols + c) * stride; }
  float* At(int r, int c) { return data.data() + (size_t(r) * ext_cols + c) * stride; }
};

// How ComputeHogMaps lays out its maps: `stride` floats per cell (>= kHogDims; the HOG values
// first, the rest left for the caller) and `extra_cols` cells per row after the map's own
// (filled by FillExtension). Writing the caller's layout directly saves a copy of every map.
struct HogLayout {
  int stride = kHogDims;
  int extra_cols = 0;
};

// The feature map of an 8-bit grey or BGR image whose size is a multiple of `cell` (extra
// pixels at the right and bottom are ignored). `wrap_x`: the image is a full panorama.
HogMap ComputeHog(const cv::Mat& image, int cell, bool wrap_x);
// The same into `out`, reusing its buffer.
void ComputeHog(const cv::Mat& image, int cell, bool wrap_x, HogMap* out);
// Maps of horizontally stretched cells from one gradient pass: map i has cols[i] cells across
// the whole image width (cells of image.cols / cols[i] px, possibly fractional, and `cell` px
// high), so a box k times narrower than a template appears at the template's aspect when
// cols[i] = k · image.cols / cell. Every cols[i] >= image.cols / cell. Fills (*out)[0 ..
// cols.size()), reusing out's buffers; out is never shrunk.
void ComputeHogMaps(const cv::Mat& image, int cell, bool wrap_x, const std::vector<int>& cols, std::vector<HogMap>* out,
                    HogLayout layout = {});
// Copies cells [0, ext_cols − cols) of every row, all `stride` floats, to cells [cols, ext_cols):
// on a panorama a window starting near the right edge then reads contiguous memory.
void FillExtension(HogMap* map);

// Internal, public for tests: the 31 features of one cell from its 18-bin orientation histogram
// and the inverse norms of the four 2 × 2-cell blocks around it (order (dr, dc) = (-1,-1),
// (-1,0), (0,-1), (0,0)). HogCellFeatures uses AVX2 registers where the CPU has them (chosen at
// run time) and gives bit-identical values to the portable loop.
void HogCellFeatures(const float* hist, const float inv_norms[4], float* out);
void HogCellFeaturesPortable(const float* hist, const float inv_norms[4], float* out);

// The cells [r0, r0+rows) × [c0, c0+cols) of a map as one vector (columns taken modulo the
// map's width when wrap_x, else they must be inside).
std::vector<float> HogWindow(const HogMap& map, int r0, int c0, int rows, int cols, bool wrap_x);

}  // namespace slowmark
