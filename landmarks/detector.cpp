#include "landmarks/detector.h"
#include "landmarks/landmark_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <iomanip>
#include <random>
#include <sstream>
#include <set>

#include "core/parallel_for.h"
#include "core/limits.h"
#include "core/atomic_file.h"
#include "core/model_folder.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/image_crop.h"
#include "core/json_read.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/typed_arrays.h"
#include "landmarks/hog.h"
#include "landmarks/window_scores.h"

namespace slowmark {
namespace {

constexpr const char* kFormat = "slowmark-landmark-detector";
constexpr const char* kWeightsFile = "weights.bin";

// Colour per cell (ColourDims() channels after the 31 HOG ones): the mean colour of the cell's
// pixels as chromaticity b = B / S, r = R / S (S = B + G + R + 3) and brightness S / 768.
constexpr int kColourDims = 3;

int CellDims(const DetectorOptions& o) { return kHogDims + (o.colour ? kColourDims : 0); }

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
int LevelCell(double scale, int cell) { return scale < 1 && cell % 2 == 0 && cell >= 4 ? cell / 2 : cell; }

// Column prefix sums of each cell row of an 8-bit BGR or grey image, per channel (grey: one):
// prefix[(r · (width + 1) + x) · channels + ch] = Σ of channel ch over columns < x and rows
// [r · cell, (r + 1) · cell). The area mean of any cell of any width is two lookups away.
void CellRowPrefix(const cv::Mat& image, int cell, int rows, std::vector<int>& prefix) {
  const int ch = image.channels(), width = image.cols;
  prefix.assign(size_t(rows) * (width + 1) * ch, 0);
  thread_local std::vector<int> sums;
  for (int r = 0; r < rows; ++r) {
    sums.assign(size_t(width) * ch, 0);
    for (int y = r * cell; y < (r + 1) * cell; ++y) {
      const uchar* p = image.ptr<uchar>(y);
      for (int i = 0; i < width * ch; ++i) sums[size_t(i)] += p[i];
    }
    int* out = prefix.data() + size_t(r) * (width + 1) * ch;
    for (int x = 0; x < width; ++x)
      for (int k = 0; k < ch; ++k) out[(x + 1) * ch + k] = out[x * ch + k] + sums[size_t(x) * ch + k];
  }
}

// Writes the 3 colour values of every cell of `map` (cells of width / map.cols px, possibly
// fractional, `cell` rows) after its HOG values: b / (b + g + r + 3), r / (b + g + r + 3) and
// (b + g + r + 3) / 768 of the cell's mean colour. The means are area means (a partly covered
// column counts by its covered part) rounded to integers: what cv::resize INTER_AREA gives.
void FillColour(const std::vector<int>& prefix, int width, int channels, int cell, HogMap& map) {
  const double cell_w = double(width) / map.cols, inv_area = 1.0 / (cell_w * cell);
  // Cell borders t_c = c · cell_w (c = 0..cols, the last clamped to the width): the prefix
  // column below each and the fraction beyond it, the same for every row.
  thread_local std::vector<int> column;
  thread_local std::vector<double> fraction, integral;
  column.resize(size_t(map.cols) + 1);
  fraction.resize(size_t(map.cols) + 1);
  integral.resize((size_t(map.cols) + 1) * 3);
  for (int c = 0; c <= map.cols; ++c) {
    const double t = std::min(double(width), c * cell_w);
    column[size_t(c)] = std::min(width - 1, int(t));
    fraction[size_t(c)] = t - column[size_t(c)];
  }
  for (int r = 0; r < map.rows; ++r) {
    const int* row = prefix.data() + size_t(r) * (width + 1) * channels;
    // Σ over columns [0, t_c) of each channel (grey: the one channel three times).
    for (int c = 0; c <= map.cols; ++c) {
      const int x = column[size_t(c)];
      for (int k = 0; k < 3; ++k) {
        const int kk = channels == 3 ? k : 0;
        integral[size_t(c) * 3 + k] =
            row[x * channels + kk] + fraction[size_t(c)] * (row[(x + 1) * channels + kk] - row[x * channels + kk]);
      }
    }
    for (int c = 0; c < map.cols; ++c) {
      float mean[3];
      for (int k = 0; k < 3; ++k)
        mean[k] = float(cvRound((integral[size_t(c + 1) * 3 + k] - integral[size_t(c) * 3 + k]) * inv_area));
      const float sum = mean[0] + mean[1] + mean[2] + 3;
      float* out = map.At(r, c) + kHogDims;
      out[0] = mean[0] / sum;
      out[1] = mean[2] / sum;
      out[2] = sum / 768.f;
    }
  }
}

// Downscaling a level by f < 1 px per px: first by the largest integer factor q <= 1/f that
// divides the image width (mean of q × q blocks, cv::resize's fast INTER_AREA path), then by
// the rest (f·q in (0.5, 1]) bilinearly. OpenCV's generic area resampling cost 1-2 ms per
// level, whatever the output size; bilinear sampling at factors above 0.5 skips no pixel row
// or column entirely, and on sim18 the detector was as accurate (docs/results/landmarks.md).
int PreDecimation(double f, int width) {
  int q = f < 1 ? int(std::floor(1 / f + 1e-9)) : 1;
  while (q > 1 && width % q != 0) --q;
  return q;
}

// Rows [j0, j1) of the vertical bilinear resampling of `src` (rows [i_lo, ...) of an image
// of `rows` rows, all the rows that those need) to `lh` rows: row j samples source row
// (j + 0.5) · rows / lh − 0.5 (clamped), with 8-bit weights (16-bit arithmetic, which GCC
// vectorizes in 16-byte vectors at -O3). A row's values do not depend on the band it is
// computed in.
void ResampleRows(const cv::Mat& src, int i_lo, int rows, int lh, int j0, int j1, cv::Mat& out) {
  out.create(j1 - j0, src.cols, src.type());
  const double ratio = double(rows) / lh;
  const int n = src.cols * src.channels();
  for (int j = j0; j < j1; ++j) {
    const double sy = std::clamp((j + 0.5) * ratio - 0.5, 0.0, double(rows - 1));
    const int i = std::min(int(sy), rows - 1);
    const std::uint16_t wb = std::uint16_t(std::lround((sy - i) * 256)), wa = std::uint16_t(256 - wb);
    const uchar* __restrict a = src.ptr<uchar>(i - i_lo);
    const uchar* __restrict b = src.ptr<uchar>(std::min(i + 1, i_lo + src.rows - 1) - i_lo);
    uchar* __restrict d = out.ptr<uchar>(j - j0);
    if (wb == 0) {
      std::memcpy(d, a, size_t(n));
      continue;
    }
    for (int x = 0; x < n; ++x) d[x] = uchar(std::uint16_t(a[x] * wa + b[x] * wb + 128) >> 8);
  }
}

// Fills levels[i] (buffers reused) with the level of the image at `scale` and horizontal
// stretch stretches[i], from one resampling and one gradient pass, on the level rows that cover
// original rows [y0, y1) (all when y1 <= y0), in whole cells. The level's rows and its cell
// grid are those of the whole image's level, whatever the band: a window's features do not
// depend on which other models' rows the pyramid covers.
void MakeLevels(const cv::Mat& full, double scale, const std::vector<double>& stretches, const DetectorOptions& o,
                bool wrap, int max_tw, Level* levels, int y0 = 0, int y1 = 0) {
  if (y1 <= y0) {
    y0 = 0;
    y1 = full.rows;
  }
  const int cell = LevelCell(scale, o.cell);
  const double f = double(cell) / (o.cell * scale);  // level px per original px
  const int q = PreDecimation(f, full.cols);
  // The whole image's level: rows / q decimated rows resampled to lh rows, lw columns.
  const int rows_d = std::max(1, full.rows / q);
  const int lh = std::max(cell, int(std::lround(full.rows * f)));
  const int lw = std::max(cell, int(std::lround(full.cols * f / cell)) * cell);
  const double px = double(q) * rows_d / lh;  // original px per level row
  const int top = lh / cell * cell;
  const int j0 = std::min(top - cell, int(std::floor(y0 / px)) / cell * cell);
  const int j1 = std::clamp((int(std::ceil(y1 / px)) + cell - 1) / cell * cell, j0 + cell, top);
  // The decimated rows that rows [j0, j1) sample.
  const int i_lo = std::clamp(int(std::floor((j0 + 0.5) * rows_d / double(lh) - 0.5)), 0, rows_d - 1);
  const int i_hi = std::clamp(int(std::floor((j1 - 0.5) * rows_d / double(lh) - 0.5)) + 1, i_lo, rows_d - 1);
  thread_local cv::Mat decimated, vertical, resized;
  cv::Mat src = full.rowRange(i_lo * q, (i_hi + 1) * q);
  if (q > 1) {  // cv::resize's fast path for exact integer factors (block means)
    cv::resize(src, decimated, cv::Size(full.cols / q, i_hi - i_lo + 1), 0, 0, cv::INTER_AREA);
    src = decimated;
  }
  ResampleRows(src, i_lo, rows_d, lh, j0, j1, vertical);
  src = vertical;
  if (lw != src.cols) {  // columns only: each row on its own
    cv::resize(src, resized, cv::Size(lw, src.rows), 0, 0, cv::INTER_LINEAR);
    src = resized;
  }
  std::vector<int> cols;
  for (double k : stretches) cols.push_back(std::max(lw / cell, int(std::lround(lw / cell * k))));
  thread_local std::vector<HogMap> maps;  // the levels' own maps, swapped in and out (no copies)
  maps.resize(stretches.size());
  for (size_t i = 0; i < stretches.size(); ++i) std::swap(maps[i], levels[i].map);
  ComputeHogMaps(src, cell, wrap, cols, &maps, {CellDims(o), wrap ? max_tw - 1 : 0});
  thread_local std::vector<int> prefix;
  if (o.colour) CellRowPrefix(src, cell, maps[0].rows, prefix);
  for (size_t i = 0; i < stretches.size(); ++i) {
    Level& level = levels[i];
    std::swap(maps[i], level.map);
    level.scale = scale;
    level.y0 = j0 * px;
    level.cell_x = double(full.cols) / cols[i];
    level.cell_y = cell * px;
    level.stretch = level.cell_y / level.cell_x;
    if (o.colour) FillColour(prefix, src.cols, src.channels(), cell, level.map);
    FillExtension(&level.map);
  }
}

// Which stretches a pyramid has: every one of the options (training: positives, mining) or
// only those up to max_search_stretch (detection and calibration).
enum class LevelSet { kTraining, kSearch };

// The stretches at `scale`: 1, and the others at every stretch_scale_every-th scale of the
// pyramid's grid (min_level_scale · scale_step^i).
// A stretch k is also skipped where its cells would be narrower than min_stretched_cell
// original px (finer than the image resolves).
std::vector<double> StretchesAt(double scale, const DetectorOptions& o, LevelSet set) {
  const long i = std::lround(std::log(scale / o.min_level_scale) / std::log(o.scale_step));
  std::vector<double> out = {1.0};
  if (i % o.stretch_scale_every != 0) return out;
  for (double k : o.stretch)
    if (k > 1 && o.cell * scale / k >= o.min_stretched_cell && (set == LevelSet::kTraining || k <= o.max_search_stretch))
      out.push_back(k);
  return out;
}

double SmallestAugment(const DetectorOptions& o) {
  double a = 1;
  for (double s : o.augment_scales) a = std::min(a, s);
  return a;
}

bool ModelUsesScale(const LandmarkModel& m, double scale, const DetectorOptions& o) {
  const double h = m.cells_h * o.cell * scale;  // approximately the template height in px
  const double slack = std::sqrt(o.scale_step);
  return h >= m.min_box_h * SmallestAugment(o) * o.min_scale_factor / slack &&
         h <= m.max_box_h * o.max_scale_factor * slack;
}

// Row prior (a camera at a fixed height): a box of height h has its centre near row
// a + b·h, within tolerance + frac·h. Returns the allowed centre rows [lo, hi].
std::pair<double, double> CentreRange(const LandmarkModel& m, double h, const DetectorOptions& o, int image_rows) {
  if (!o.row_prior || !(m.prior_tolerance > 0)) return {-1e9, 1e9};
  const double c = m.prior_a + m.prior_b * h, tol = m.prior_tolerance + o.prior_tolerance_fraction * h;
  (void)image_rows;
  return {c - tol, c + tol};
}

// Original rows a level at `scale` needs for model m (window rows plus 2 cells of context),
// clamped to the image; empty (first >= second) when no window fits.
std::pair<int, int> RowBand(const LandmarkModel& m, double scale, const DetectorOptions& o, int image_rows) {
  const double h = m.cells_h * o.cell * scale;
  const auto [lo, hi] = CentreRange(m, h, o, image_rows);
  const double pad = 2 * o.cell * scale + 2;
  const int y0 = std::max(0, int(std::floor(lo - h / 2 - pad)));
  const int y1 = std::min(image_rows, int(std::ceil(hi + h / 2 + pad)));
  return {y0, y1};
}

Box WindowBox(const LandmarkModel& m, const Level& level, int r, int c, double pano_width) {
  Box b{c * level.cell_x, level.y0 + r * level.cell_y, m.cells_w * level.cell_x, m.cells_h * level.cell_y};
  if (pano_width > 0) b.x = WrapX(b.x, pano_width);
  return b;
}

// Window rows [r0, r1) of model m at the level whose centres obey the row prior.
std::pair<int, int> WindowRows(const LandmarkModel& m, const Level& level, const DetectorOptions& o, int image_rows) {
  const int rows = level.rows() - m.cells_h + 1;
  const double h = m.cells_h * level.cell_y;
  const auto [lo, hi] = CentreRange(m, h, o, image_rows);
  // centre(r) = y0 + (r·cell + cells_h·cell/2)·sy
  const double step = level.cell_y, off = level.y0 + 0.5 * h;
  const int r0 = std::max(0, int(std::ceil((lo - off) / step)));
  const int r1 = std::min(rows, int(std::floor((hi - off) / step)) + 1);
  return {r0, std::max(r0, r1)};
}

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

std::vector<float> Window(const LandmarkModel& m, const Level& level, int r, int c) {
  std::vector<float> x;
  x.reserve(size_t(m.cells_w) * m.cells_h * level.map.stride);
  for (int dy = 0; dy < m.cells_h; ++dy) x.insert(x.end(), level.At(r + dy, c), level.At(r + dy, c) + m.cells_w * level.map.stride);
  return x;
}

std::vector<double> ScalesFor(const std::vector<LandmarkModel>& models, const DetectorOptions& o, int image_height) {
  double lo = 1e30, hi = 0;
  for (const LandmarkModel& m : models) {
    lo = std::min(lo, m.min_box_h * SmallestAugment(o) * o.min_scale_factor / (m.cells_h * o.cell));
    hi = std::max(hi, std::min(m.max_box_h * o.max_scale_factor / (m.cells_h * o.cell),
                               double(image_height) / (m.cells_h * o.cell)));
  }
  lo = std::max(lo, o.min_level_scale);
  std::vector<double> scales;
  for (double s = lo; s <= hi * 1.0001; s *= o.scale_step) scales.push_back(s);
  if (scales.empty()) scales.push_back(std::max(o.min_level_scale, std::min(1.0, hi)));
  return scales;
}

struct Pyramid {
  std::vector<Level> levels;
};

// One level per scale that some model uses, covering the union of the models' row bands.
// Fills `p`, reusing its buffers (no fresh pages per frame when p is kept between frames).
void MakePyramid(const cv::Mat& image, const std::vector<double>& scales, const DetectorOptions& o, bool wrap,
                 const std::vector<const LandmarkModel*>& models, LevelSet set, Pyramid& p) {
  int max_tw = 1;
  for (const LandmarkModel* m : models) max_tw = std::max(max_tw, m->cells_w);
  std::vector<std::pair<double, std::pair<int, int>>> wanted;
  for (double s : scales) {
    if (image.rows / s < o.cell * 2 || image.cols / s < o.cell * 2) continue;
    int y0 = image.rows, y1 = 0;
    for (const LandmarkModel* m : models) {
      if (!ModelUsesScale(*m, s, o)) continue;
      const auto [a, b] = RowBand(*m, s, o, image.rows);
      if (b - a < m->cells_h * o.cell * s) continue;
      y0 = std::min(y0, a);
      y1 = std::max(y1, b);
    }
    if (y1 > y0) wanted.push_back({s, {y0, y1}});
  }
  std::vector<size_t> first(wanted.size() + 1, 0);
  for (size_t k = 0; k < wanted.size(); ++k) first[k + 1] = first[k] + StretchesAt(wanted[k].first, o, set).size();
  p.levels.resize(first.back());
  cv::parallel_for_(cv::Range(0, int(wanted.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k)
      MakeLevels(image, wanted[size_t(k)].first, StretchesAt(wanted[size_t(k)].first, o, set), o, wrap, max_tw,
                 &p.levels[first[size_t(k)]], wanted[size_t(k)].second.first, wanted[size_t(k)].second.second);
  });
}

struct Best {
  double score = -1e30;
  Box box;
  bool found = false;
  double scale = 1, stretch = 1;  // the level the box was found at
};

// Best window of model m over a pyramid; `exclude` (IoU >= negative_iou) is skipped when given.
Best BestWindow(const LandmarkModel& m, const Pyramid& p, const DetectorOptions& o, double pano_width,
                int image_rows, const Box* exclude = nullptr) {
  Best best;
  for (const Level& level : p.levels) {
    if (!ModelUsesScale(m, level.scale, o)) continue;
    Scan(m, level, pano_width > 0, o, image_rows, [&](int r, int c, float s) {
      if (s <= best.score) return;
      const Box b = WindowBox(m, level, r, c, pano_width);
      if (exclude && IoU(b, *exclude, pano_width) >= o.negative_iou) return;
      best = {s, b, true, level.scale, level.stretch};
    });
  }
  return best;
}

// The box scaled about its centre by fw in width and fh in height (x wrapped on a panorama).
Box Scaled(const Box& b, double fw, double fh, double pano_width) {
  if (fw == 1 && fh == 1) return b;
  Box out{b.CenterX() - 0.5 * fw * b.w, b.CenterY() - 0.5 * fh * b.h, fw * b.w, fh * b.h};
  if (pano_width > 0) out.x = WrapX(out.x, pano_width);
  return out;
}

// A template's box (the label with the model's context) and back.
Box WithContext(const LandmarkModel& m, const Box& b, double pano_width) {
  return Scaled(b, m.context_width, m.context, pano_width);
}
Box WithoutContext(const LandmarkModel& m, const Box& b, double pano_width) {
  return Scaled(b, 1 / m.context_width, 1 / m.context, pano_width);
}

// Box refinement (refine_steps > 0): the pyramid's levels are a grid (scale steps of
// scale_step, stretches of `stretch`, stretched levels at every stretch_scale_every-th scale),
// and a box between two levels is found at the nearer one, up to ~20 % off in height and ~35 %
// in width: enough to fall below IoU 0.5 on a small or oblique landmark. The best window is
// searched again on a crop around it, at scales and stretches between and around its level's
// (refine_steps fractional steps each side, stretches up to the largest trained one), and its
// box is replaced by the best-scoring window there that overlaps it (IoU >= negative_iou).
// The score stays the pyramid's: the thresholds are calibrated on it.
// The refinement's stretch span (a factor each side of the level's stretch: one step of the
// default stretch grid; 3.2 let the box drift to wrong shapes on sim18, docs/results/landmarks.md)
// and how much finer than min_stretched_cell its cells may be (the crop is small, so the
// search can afford cells of half a pixel: far oblique views are 3-6 px wide).
constexpr double kRefineStretchSpan = 1.8;
constexpr double kRefineCellFactor = 0.5;
std::vector<double> RefineStretches(double stretch, int n, const DetectorOptions& o) {
  const double max_stretch = *std::max_element(o.stretch.begin(), o.stretch.end());
  std::vector<double> out;
  for (int i = -n; i <= n; ++i) {
    const double k = std::clamp(stretch * std::pow(kRefineStretchSpan, double(i) / n), 1.0, max_stretch);
    if (out.empty() || k > out.back() + 1e-6) out.push_back(k);
  }
  return out;
}

// One refinement level's window scores (crop coordinates), kept for the sub-cell fit.
struct RefineScores {
  int j = 0;           // scale step, -n..n
  double stretch = 1;  // nominal stretch
  double cell_x = 1, cell_y = 1, y0 = 0;
  int rows = 0, cols = 0;  // windows
  std::vector<float> grid;
  float At(int r, int c) const { return grid[size_t(r) * size_t(cols) + size_t(c)]; }
  Box WindowAt(const LandmarkModel& m, int r, int c) const {
    return {c * cell_x, y0 + r * cell_y, m.cells_w * cell_x, m.cells_h * cell_y};
  }
};

// The peak of the parabola through (-1, lo), (0, mid), (1, hi), within [-0.5, 0.5] (0 unless
// mid is a strict local maximum's neighbourhood: concave).
double ParabolaPeak(double lo, double mid, double hi) {
  const double d = lo - 2 * mid + hi;
  return d < 0 ? std::clamp(0.5 * (lo - hi) / d, -0.5, 0.5) : 0.0;
}

// The best score at scale step j and nominal stretch k among windows meeting `ref` at IoU >=
// 0.5 (-inf when that level was not built).
double NeighbourBest(const LandmarkModel& m, const std::vector<RefineScores>& all, int j, double k, const Box& ref) {
  double v = -std::numeric_limits<double>::infinity();
  for (const RefineScores& sc : all) {
    if (sc.j != j || std::abs(sc.stretch - k) > 1e-9) continue;
    for (int r = 0; r < sc.rows; ++r)
      for (int c = 0; c < sc.cols; ++c)
        if (sc.At(r, c) > v && IoU(sc.WindowAt(m, r, c), ref) >= 0.5) v = sc.At(r, c);
  }
  return v;
}

// Sub-cell refinement (refine_subcell): the best window's box moved and resized to the peak of
// a parabola through its score and its neighbours' in column, row, scale step and stretch step.
Box SubcellBox(const LandmarkModel& m, const std::vector<RefineScores>& all, const RefineScores& b, int r, int c,
               double scale_span, int n, const std::vector<double>& stretches) {
  const Box ref = b.WindowAt(m, r, c);
  Box box = ref;
  const double mid = b.At(r, c);
  if (c > 0 && c + 1 < b.cols) box.x += b.cell_x * ParabolaPeak(b.At(r, c - 1), mid, b.At(r, c + 1));
  if (r > 0 && r + 1 < b.rows) box.y += b.cell_y * ParabolaPeak(b.At(r - 1, c), mid, b.At(r + 1, c));
  const double lo_s = NeighbourBest(m, all, b.j - 1, b.stretch, ref), hi_s = NeighbourBest(m, all, b.j + 1, b.stretch, ref);
  if (std::isfinite(lo_s) && std::isfinite(hi_s)) {
    const double f = std::pow(scale_span, ParabolaPeak(lo_s, mid, hi_s) / n);
    box = Scaled(box, f, f, 0);
  }
  const size_t i = size_t(std::find(stretches.begin(), stretches.end(), b.stretch) - stretches.begin());
  if (i > 0 && i + 1 < stretches.size()) {
    const double lo = NeighbourBest(m, all, b.j, stretches[i - 1], ref), hi = NeighbourBest(m, all, b.j, stretches[i + 1], ref);
    if (std::isfinite(lo) && std::isfinite(hi)) {
      const double t = ParabolaPeak(lo, mid, hi);
      const double k = std::pow((t > 0 ? stretches[i + 1] : stretches[i - 1]) / b.stretch, std::abs(t));
      box = Scaled(box, 1 / k, 1, 0);
    }
  }
  return box;
}

Box RefineBox(const LandmarkModel& m, const cv::Mat& image, const Best& best, const DetectorOptions& o,
              double pano_width) {
  const int n = o.refine_steps;
  if (n <= 0 || !best.found) return best.box;
  const bool wrap = pano_width > 0;
  // Scales: the level's ± stretch_scale_every steps (the stretched grid's spacing) in 2n + 1
  // points; stretches: a factor kRefineStretchSpan each side in 2n + 1 points, within
  // [1, the largest trained stretch].
  const double scale_span = std::pow(o.scale_step, best.stretch > 1 ? o.stretch_scale_every : 1);
  const std::vector<double> stretches = RefineStretches(best.stretch, n, o);
  // The crop: the box and one box of context each side (plus 2 cells), whole rows band.
  const double big_cell = o.cell * best.scale * scale_span;
  const int x0 = int(std::floor(best.box.x - best.box.w - 2 * big_cell));
  const int w = int(std::ceil(3 * best.box.w + 4 * big_cell));
  const int y0 = std::max(0, int(std::floor(best.box.y - 0.5 * best.box.h - 2 * big_cell)));
  const int y1 = std::min(image.rows, int(std::ceil(best.box.y + 1.5 * best.box.h + 2 * big_cell)));
  if (y1 - y0 < 2 * o.cell || w < 2 * o.cell) return best.box;
  const cv::Mat crop = CropWrapped(image, x0, y0, std::min(w, wrap ? image.cols : w), y1 - y0, wrap);
  const Box local{best.box.x - x0, best.box.y - y0, best.box.w, best.box.h};
  thread_local std::vector<RefineScores> all;
  thread_local std::vector<Level> levels;
  all.clear();
  double best_score = -1e30;
  int bi = -1, br = 0, bc = 0;
  for (int j = -n; j <= n; ++j) {
    const double s = best.scale * std::pow(scale_span, double(j) / n);
    if (crop.rows / s < o.cell * 2 || crop.cols / s < o.cell * 2) continue;
    std::vector<double> ks;
    for (double k : stretches)
      if (k == 1 || o.cell * s / k >= kRefineCellFactor * o.min_stretched_cell) ks.push_back(k);
    levels.resize(ks.size());
    MakeLevels(crop, s, ks, o, false, m.cells_w, levels.data());
    for (size_t i = 0; i < ks.size(); ++i) {
      const Level& level = levels[i];
      RefineScores sc{j, ks[i], level.cell_x, level.cell_y, level.y0,
                      level.rows() - m.cells_h + 1, level.cols() - m.cells_w + 1, {}};
      if (sc.rows <= 0 || sc.cols <= 0) continue;
      sc.grid.resize(size_t(sc.rows) * size_t(sc.cols));
      ScanWindows(m, level, 0, sc.rows, sc.cols, [&](int r, int c, float score) {
        sc.grid[size_t(r) * size_t(sc.cols) + size_t(c)] = score;
        if (score <= best_score || IoU(WindowBox(m, level, r, c, 0), local) < o.negative_iou) return;
        best_score = score;
        bi = int(all.size()), br = r, bc = c;
      });
      all.push_back(std::move(sc));
    }
  }
  if (bi < 0) return best.box;
  const RefineScores& b = all[size_t(bi)];
  const Box box = o.refine_subcell ? SubcellBox(m, all, b, br, bc, scale_span, n, stretches) : b.WindowAt(m, br, bc);
  Box out{box.x + x0, box.y + y0, box.w, box.h};
  if (wrap) out.x = WrapX(out.x, pano_width);
  return out;
}

}  // namespace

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

// ---------------------------------------------------------------------------------------
// LandmarkDetector

LandmarkDetector::LandmarkDetector(DetectorOptions options, CameraModel camera, std::vector<LandmarkModel> models)
    : options_(std::move(options)), camera_(camera), models_(std::move(models)) {}

const LandmarkModel& LandmarkDetector::model(int landmark) const {
  for (const LandmarkModel& m : models_)
    if (m.id == landmark) return m;
  throw Error("detector: no model for landmark " + std::to_string(landmark));
}

std::vector<double> LandmarkDetector::LevelScales() const { return ScalesFor(models_, options_, camera_.height); }

std::vector<LandmarkDetection> LandmarkDetector::DetectBest(const cv::Mat& image) const {
  if (image.cols != camera_.width || image.rows != camera_.height)
    throw Error("detector: image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", the detector was trained on " + std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  const bool wrap = camera_.type == CameraModelType::kPanorama;
  const double pano_width = wrap ? camera_.width : 0.0;
  std::vector<const LandmarkModel*> models;
  for (const LandmarkModel& m : models_) models.push_back(&m);
  thread_local Pyramid pyramid;
  MakePyramid(image, LevelScales(), options_, wrap, models, LevelSet::kSearch, pyramid);
  std::vector<LandmarkDetection> out;
  for (const LandmarkModel& m : models_) {
    const Best best = BestWindow(m, pyramid, options_, pano_width, image.rows);
    if (!best.found) continue;
    const Box box = WithoutContext(m, RefineBox(m, image, best, options_, pano_width), pano_width);
    out.push_back({m.id, box, best.score, best.score >= m.threshold});
  }
  return out;
}

std::vector<LandmarkDetection> LandmarkDetector::Detect(const cv::Mat& image) const {
  std::vector<LandmarkDetection> all = DetectBest(image), accepted;
  for (const LandmarkDetection& d : all)
    if (d.accepted) accepted.push_back(d);
  return accepted;
}

namespace {

nlohmann::json OptionsJson(const DetectorOptions& o) {
  return {{"cell", o.cell},
          {"template_cells", o.template_cells},
          {"max_template_cells", o.max_template_cells},
          {"template_cell_px", o.template_cell_px},
          {"min_template_side", o.min_template_side},
          {"scale_step", o.scale_step},
          {"min_scale_factor", o.min_scale_factor},
          {"max_scale_factor", o.max_scale_factor},
          {"min_level_scale", o.min_level_scale},
          {"augment_scales", o.augment_scales},
          {"stretch", o.stretch},
          {"stretch_scale_every", o.stretch_scale_every},
          {"min_stretched_cell", o.min_stretched_cell},
          {"max_search_stretch", o.max_search_stretch},
          {"max_positive_frames", o.max_positive_frames},
          {"occluded_positives", o.occluded_positives},
          {"random_negatives", o.random_negatives},
          {"hard_rounds", o.hard_rounds},
          {"hard_per_frame", o.hard_per_frame},
          {"mining_frames", o.mining_frames},
          {"negative_iou", o.negative_iou},
          {"validation_every", o.validation_every},
          {"threshold_quantile", o.threshold_quantile},
          {"calibration_frames", o.calibration_frames},
          {"refine_steps", o.refine_steps},
          {"refine_subcell", o.refine_subcell},
          {"context_above_camera", o.context_above_camera},
          {"contexts", o.contexts},
          {"context_widths", o.context_widths},
          {"far_validation_scales", o.far_validation_scales},
          {"row_prior", o.row_prior},
          {"colour", o.colour},
          {"prior_min_tolerance", o.prior_min_tolerance},
          {"prior_tolerance_fraction", o.prior_tolerance_fraction},
          {"svm", {{"c", o.svm.c}, {"positive_weight", o.svm.positive_weight}, {"max_epochs", o.svm.max_epochs},
                   {"tolerance", o.svm.tolerance}, {"bias_feature", o.svm.bias_feature}}},
          {"anchor_boards", {{"hide", o.anchor_boards.hide}, {"mine_shown", o.anchor_boards.mine_shown},
                             {"left", o.anchor_boards.left},
                             {"right", o.anchor_boards.right}, {"top", o.anchor_boards.top},
                             {"bottom", o.anchor_boards.bottom}, {"feather_px", o.anchor_boards.feather_px}}},
          {"random_seed", o.random_seed}};
}

template <typename T>
T JsonGet(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Error(where + ": field '" + key + "': missing");
  try {
    return JsonGetExact<T>(j.at(key), where, 0, key);  // integers exactly (core/json_read.h)
  } catch (const nlohmann::json::exception&) {
    throw Error(where + ": field '" + key + "': wrong type (" + j.at(key).dump() + ")");
  }
}

DetectorOptions OptionsFromJson(const nlohmann::json& j, const std::string& where) {
  DetectorOptions o;
  o.cell = JsonGet<int>(j, "cell", where);
  o.template_cells = JsonGet<int>(j, "template_cells", where);
  // Models before max_template_cells had template_cells for every landmark.
  o.max_template_cells =
      j.contains("max_template_cells") ? JsonGet<int>(j, "max_template_cells", where) : o.template_cells;
  o.template_cell_px = j.contains("template_cell_px") ? JsonGet<double>(j, "template_cell_px", where) : 6.0;
  o.min_template_side = JsonGet<int>(j, "min_template_side", where);
  o.scale_step = JsonGet<double>(j, "scale_step", where);
  o.min_scale_factor = JsonGet<double>(j, "min_scale_factor", where);
  o.max_scale_factor = JsonGet<double>(j, "max_scale_factor", where);
  o.min_level_scale = JsonGet<double>(j, "min_level_scale", where);
  o.augment_scales = JsonGet<std::vector<double>>(j, "augment_scales", where);
  // Models of the first format 3 commit have no stretched levels.
  o.stretch = j.contains("stretch") ? JsonGet<std::vector<double>>(j, "stretch", where) : std::vector<double>{1.0};
  o.stretch_scale_every = j.contains("stretch_scale_every") ? JsonGet<int>(j, "stretch_scale_every", where) : 1;
  o.min_stretched_cell = j.contains("min_stretched_cell") ? JsonGet<double>(j, "min_stretched_cell", where) : 1.0;
  // Models before max_search_stretch searched every stretch they were trained with.
  o.max_search_stretch = j.contains("max_search_stretch") ? JsonGet<double>(j, "max_search_stretch", where) : 8.0;
  o.max_positive_frames = JsonGet<int>(j, "max_positive_frames", where);
  // Models before occluded_positives had none.
  o.occluded_positives = j.contains("occluded_positives") ? JsonGet<int>(j, "occluded_positives", where) : 0;
  o.random_negatives = JsonGet<int>(j, "random_negatives", where);
  o.hard_rounds = JsonGet<int>(j, "hard_rounds", where);
  o.hard_per_frame = JsonGet<int>(j, "hard_per_frame", where);
  o.mining_frames = JsonGet<int>(j, "mining_frames", where);
  o.negative_iou = JsonGet<double>(j, "negative_iou", where);
  o.validation_every = JsonGet<int>(j, "validation_every", where);
  o.threshold_quantile = JsonGet<double>(j, "threshold_quantile", where);
  // Models before calibration_frames were calibrated on the held-out validation frames alone.
  o.calibration_frames = j.contains("calibration_frames") ? JsonGet<int>(j, "calibration_frames", where) : 0;
  // Models before refine_steps kept the pyramid's boxes.
  o.refine_steps = j.contains("refine_steps") ? JsonGet<int>(j, "refine_steps", where) : 0;
  // Models before refine_subcell kept the refinement's grid boxes.
  o.refine_subcell = j.contains("refine_subcell") ? JsonGet<bool>(j, "refine_subcell", where) : false;
  // Models before context_above_camera chose every landmark's context from `contexts`.
  o.context_above_camera = j.contains("context_above_camera") ? JsonGet<double>(j, "context_above_camera", where) : 0.0;
  // Models before contexts had none.
  o.contexts = j.contains("contexts") ? JsonGet<std::vector<double>>(j, "contexts", where) : std::vector<double>{1.0};
  // Models before context_widths grew the width as the height.
  o.context_widths = j.contains("context_widths") ? JsonGet<std::vector<double>>(j, "context_widths", where)
                                                  : std::vector<double>{};
  o.far_validation_scales = j.contains("far_validation_scales")
                                ? JsonGet<std::vector<double>>(j, "far_validation_scales", where)
                                : std::vector<double>{};
  o.row_prior = JsonGet<bool>(j, "row_prior", where);
  o.colour = JsonGet<bool>(j, "colour", where);
  o.prior_min_tolerance = JsonGet<double>(j, "prior_min_tolerance", where);
  o.prior_tolerance_fraction = JsonGet<double>(j, "prior_tolerance_fraction", where);
  const nlohmann::json svm = JsonGet<nlohmann::json>(j, "svm", where);
  o.svm.c = JsonGet<double>(svm, "c", where + " svm");
  o.svm.positive_weight = JsonGet<double>(svm, "positive_weight", where + " svm");
  o.svm.max_epochs = JsonGet<int>(svm, "max_epochs", where + " svm");
  o.svm.tolerance = JsonGet<double>(svm, "tolerance", where + " svm");
  o.svm.bias_feature = JsonGet<double>(svm, "bias_feature", where + " svm");
  o.random_seed = JsonGet<std::uint64_t>(j, "random_seed", where);
  // Models before anchor_boards were trained on the frames as recorded.
  o.anchor_boards.hide = false;
  if (j.contains("anchor_boards")) {
    const nlohmann::json b = JsonGet<nlohmann::json>(j, "anchor_boards", where);
    o.anchor_boards.hide = JsonGet<bool>(b, "hide", where + " anchor_boards");
    o.anchor_boards.mine_shown = JsonGet<bool>(b, "mine_shown", where + " anchor_boards");
    o.anchor_boards.left = JsonGet<double>(b, "left", where + " anchor_boards");
    o.anchor_boards.right = JsonGet<double>(b, "right", where + " anchor_boards");
    o.anchor_boards.top = JsonGet<double>(b, "top", where + " anchor_boards");
    o.anchor_boards.bottom = JsonGet<double>(b, "bottom", where + " anchor_boards");
    o.anchor_boards.feather_px = JsonGet<double>(b, "feather_px", where + " anchor_boards");
  }
  try {
    o.Check();
  } catch (const UsageError& e) {
    throw Error(where + ": options: " + e.what());
  }
  return o;
}

}  // namespace

void LandmarkDetector::Save(const std::filesystem::path& dir, bool overwrite) const {
  TypedArrayWriter arrays;
  nlohmann::json landmarks = nlohmann::json::array();
  for (const LandmarkModel& m : models_) {
    arrays.PutF32("w" + std::to_string(m.id), m.weights,
                  {std::uint64_t(m.cells_h), std::uint64_t(m.cells_w), std::uint64_t(CellDims(options_))});
    arrays.PutF32("b" + std::to_string(m.id), {m.bias}, {1});
    landmarks.push_back({{"id", m.id},
                         {"name", m.name},
                         {"cells", {m.cells_w, m.cells_h}},
                         {"threshold", m.threshold},
                         {"box_height_range", {m.min_box_h, m.max_box_h}},
                         {"max_box_width", m.max_box_w},
                         {"view_box", {m.view_w, m.view_h}},
                         {"context", m.context},
                         {"context_width", m.context_width},
                         {"row_prior", {m.prior_a, m.prior_b, m.prior_tolerance}},
                         {"positives", m.positives},
                         {"negatives", m.negatives},
                         {"validation", {{"frames", m.validation_frames},
                                         {"recall", m.validation_recall},
                                         {"precision", m.validation_precision},
                                         {"far_recall", m.far_recall},
                                         {"far_score", m.far_score}}},
                         // derived from the figures above; not read back
                         {"check", TrainVerdict(m.validation_frames, m.validation_recall, m.validation_precision).ToJson()}});
  }
  const std::string bytes = arrays.Serialize();
  nlohmann::json j = {{"format", kFormat},
                      {"format_version", kDetectorFormatVersion},
                      {"kind", "hog31-linear-svm"},
                      {"camera", camera_.ToJson()},
                      {"options", OptionsJson(options_)},
                      {"landmarks", landmarks},
                      {"files", {{kWeightsFile, FileEntry(bytes)}}}};
  AtomicDirectory folder(dir, overwrite);
  WriteFileAtomic(folder.path() / kWeightsFile, bytes);
  WriteSealedManifest(folder, "model.json", j);
  folder.Commit();
}

LandmarkDetector LandmarkDetector::Load(const std::filesystem::path& dir) {
  const std::string manifest = (dir / "model.json").string();
  const nlohmann::json j = ReadModelManifest(
      dir, {"model.json", kFormat, kDetectorFormatVersion, "a landmark detector",
            "a model from another slowmark version: train it again"});
  const DetectorOptions options = OptionsFromJson(JsonGet<nlohmann::json>(j, "options", manifest), manifest + " options");
  const CameraModel camera = CameraModel::FromJson(JsonGet<nlohmann::json>(j, "camera", manifest), manifest);
  const std::string weights_file = (dir / kWeightsFile).string();
  const nlohmann::json files = JsonGet<nlohmann::json>(j, "files", manifest);
  const nlohmann::json entry = JsonGet<nlohmann::json>(files, kWeightsFile, manifest + " files");
  const std::string bytes = ReadListedFile(dir, kWeightsFile, entry, manifest);
  const auto arrays = ParseTypedArrays(bytes, weights_file);
  std::vector<LandmarkModel> models;
  std::set<int> ids;
  for (const nlohmann::json& l : JsonGet<nlohmann::json>(j, "landmarks", manifest)) {
    LandmarkModel m;
    const std::string where = manifest + " landmarks";
    m.id = JsonGet<int>(l, "id", where);
    if (!ids.insert(m.id).second) throw Error(where + ": duplicate landmark id " + std::to_string(m.id));
    m.name = JsonGet<std::string>(l, "name", where);
    const auto cells = JsonGet<std::vector<int>>(l, "cells", where);
    if (cells.size() != 2 || cells[0] < 1 || cells[1] < 1 || cells[0] > 64 || cells[1] > 64)
      throw Error(where + ": field 'cells': must be two sizes in 1..64");
    m.cells_w = cells[0];
    m.cells_h = cells[1];
    m.threshold = JsonGet<double>(l, "threshold", where);
    const auto range = JsonGet<std::vector<double>>(l, "box_height_range", where);
    if (range.size() != 2 || !(range[0] > 0) || range[1] < range[0])
      throw Error(where + ": field 'box_height_range': must be [min, max] px > 0");
    m.min_box_h = range[0];
    m.max_box_h = range[1];
    m.max_box_w = JsonGet<double>(l, "max_box_width", where);
    const auto view = JsonGet<std::vector<double>>(l, "view_box", where);
    if (view.size() != 2 || !(view[0] > 0) || !(view[1] > 0)) throw Error(where + ": field 'view_box': must be [w, h] px > 0");
    m.view_w = view[0];
    m.view_h = view[1];
    m.context = l.contains("context") ? JsonGet<double>(l, "context", where) : 1.0;
    if (!(m.context >= 1 && m.context <= 3)) throw Error(where + ": field 'context': must be in [1, 3]");
    m.context_width = l.contains("context_width") ? JsonGet<double>(l, "context_width", where) : m.context;
    if (!(m.context_width >= 1 && m.context_width <= 3))
      throw Error(where + ": field 'context_width': must be in [1, 3]");
    const auto prior = JsonGet<std::vector<double>>(l, "row_prior", where);
    if (prior.size() != 3 || !std::isfinite(prior[0]) || !std::isfinite(prior[1]) || !(prior[2] >= 0))
      throw Error(where + ": field 'row_prior': must be [a, b, tolerance] (centre row = a + b * height, px)");
    m.prior_a = prior[0];
    m.prior_b = prior[1];
    m.prior_tolerance = prior[2];
    m.positives = JsonGet<long>(l, "positives", where);
    m.negatives = JsonGet<long>(l, "negatives", where);
    const nlohmann::json v = JsonGet<nlohmann::json>(l, "validation", where);
    m.validation_frames = JsonGet<long>(v, "frames", where);
    m.validation_recall = JsonGet<double>(v, "recall", where);
    m.validation_precision = JsonGet<double>(v, "precision", where);
    m.far_recall = v.contains("far_recall") ? JsonGet<double>(v, "far_recall", where) : 0.0;
    m.far_score = v.contains("far_score") ? JsonGet<double>(v, "far_score", where) : 0.0;
    m.weights = RequireArray(arrays, "w" + std::to_string(m.id), "f32", {m.cells_h, m.cells_w, CellDims(options)}, weights_file).F32();
    m.bias = RequireArray(arrays, "b" + std::to_string(m.id), "f32", {1}, weights_file).F32()[0];
    models.push_back(std::move(m));
  }
  if (models.empty()) throw Error(manifest + ": field 'landmarks': no landmark models");
  return LandmarkDetector(options, camera, std::move(models));
}

// ---------------------------------------------------------------------------------------
// Training

namespace {

struct TrainSet {
  std::vector<float> x;
  std::vector<int> y;
  void Add(const std::vector<float>& f, int label) {
    x.insert(x.end(), f.begin(), f.end());
    y.push_back(label);
  }
};

// The row prior (DetectorOptions::row_prior): centre row = a + b · box height, fitted by least
// squares to the boxes, then again without the residuals beyond 3 robust sigmas; tolerance =
// max(min_tolerance, 3 sigma of the inliers).
struct RowPrior {
  double a = 0, b = 0, tolerance = 0;
};
RowPrior FitRowPrior(const std::vector<Box>& boxes, double min_tolerance) {
  std::vector<std::pair<double, double>> pts;
  for (const Box& box : boxes) pts.push_back({box.h, box.CenterY()});
  RowPrior p;
  auto fit = [&](const std::vector<std::pair<double, double>>& v) {
    double mx = 0, my = 0;
    for (const auto& [h, c] : v) mx += h, my += c;
    mx /= double(v.size());
    my /= double(v.size());
    double sxx = 0, sxy = 0;
    for (const auto& [h, c] : v) sxx += (h - mx) * (h - mx), sxy += (h - mx) * (c - my);
    p.b = sxx > 1e-6 * double(v.size()) ? sxy / sxx : 0.0;
    p.a = my - p.b * mx;
  };
  auto sigma = [&](const std::vector<std::pair<double, double>>& v) {
    std::vector<double> r;
    for (const auto& [h, c] : v) r.push_back(std::abs(c - p.a - p.b * h));
    std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
    return 1.4826 * r[r.size() / 2];
  };
  fit(pts);
  const double s0 = std::max(1.0, sigma(pts));
  std::vector<std::pair<double, double>> inliers;
  for (const auto& q : pts)
    if (std::abs(q.second - p.a - p.b * q.first) <= 3 * s0) inliers.push_back(q);
  if (inliers.size() >= 3) fit(inliers);
  p.tolerance = std::max(min_tolerance, 3 * sigma(inliers.size() >= 3 ? inliers : pts));
  return p;
}

// Whether a landmark's lower edge lies below the camera's height (the row prior's horizon row
// a), from the prior of its boxes grown by `context`: the label's bottom row a + (b +
// 1/(2·context))·h grows with the box height h. A low camera sees over furniture, bushes and
// low walls to what lies above it; what reaches below it (a door, a gate) gets partly hidden
// (occluded positives), and what lies wholly above it is seen against its own wall or roof
// (context_above_camera).
bool LabelReachesBelowCamera(double prior_b, double context) { return prior_b + 0.5 / context > 0; }

class ModelTrainer {
 public:
  // frames: the labelled frames to train on and hold out from (every validation_every-th);
  // more_held_out: further labelled frames, only for calibrating the threshold.
  ModelTrainer(const Recording& rec, const DetectorOptions& o, LandmarkModel model, std::vector<std::pair<size_t, Box>> frames,
               std::vector<std::pair<size_t, Box>> more_held_out, const AnchorBoards& boards)
      : rec_(rec), o_(o), m_(std::move(model)), frames_(std::move(frames)), more_held_out_(std::move(more_held_out)),
        boards_(boards) {
    wrap_ = rec.info.camera.type == CameraModelType::kPanorama;
    pano_width_ = wrap_ ? rec.info.camera.width : 0.0;
    dims_ = m_.cells_w * m_.cells_h * CellDims(o_);
  }

  LandmarkModel Train() {
    FitPrior();
    SplitFrames();
    CollectInitial();
    Fit();
    for (int round = 0; round < o_.hard_rounds; ++round) {
      MineHard(round);
      Fit();
    }
    Calibrate();
    return m_;
  }

 private:
  std::vector<double> Scales(double image_height) const { return ScalesFor({m_}, o_, int(image_height)); }

  // A training frame as the detector will see it: with the anchor boards hidden.
  cv::Mat Load(size_t index) const {
    cv::Mat image = rec_.LoadImage(index);
    boards_.Hide(index, &image);
    return image;
  }

  Pyramid PyramidOf(const cv::Mat& image, LevelSet set = LevelSet::kTraining) const {
    Pyramid p;
    MakePyramid(image, Scales(image.rows), o_, wrap_, {&m_}, set, p);
    return p;
  }

  // The scale of the level set with stretch k closest to a template height h (px); 0 when
  // none is within a step (stretch_scale_every steps for k > 1).
  double ScaleFor(double h, int image_rows, double k) const {
    double best = 0, best_err = 1e30;
    for (double s : Scales(image_rows)) {
      const auto ks = StretchesAt(s, o_, LevelSet::kTraining);
      if (std::find(ks.begin(), ks.end(), k) == ks.end()) continue;
      const double err = std::abs(std::log(m_.cells_h * o_.cell * s / h));
      if (err < best_err) {
        best_err = err;
        best = s;
      }
    }
    return best_err <= std::log(o_.scale_step) * (k > 1 ? o_.stretch_scale_every : 1) ? best : 0.0;
  }

  void SplitFrames() {
    for (size_t k = 0; k < frames_.size(); ++k)
      (int(k % size_t(o_.validation_every)) == o_.validation_every - 1 ? validation_ : train_).push_back(frames_[k]);
    if (train_.empty()) std::swap(train_, validation_);
  }

  // The stretch (of the options) closest to the one that gives `box` the template's aspect.
  double StretchFor(const Box& box) const {
    const double want = (double(m_.cells_w) / m_.cells_h) / (box.w / box.h);
    double best = 1, best_err = 1e30;
    for (double k : o_.stretch)
      if (std::abs(std::log(k / want)) < best_err) {
        best_err = std::abs(std::log(k / want));
        best = k;
      }
    return best;
  }

  // The window closest to `box` at the level (of the training level set) closest to its
  // height, computed on the rows around the box only (nullopt when none fits).
  std::optional<std::vector<float>> Positive(const cv::Mat& image, const Box& box) const {
    const double k = StretchFor(box);
    const double s = ScaleFor(box.h, image.rows, k);
    if (!(s > 0)) return std::nullopt;
    const double pad = (2 + m_.cells_h) * o_.cell * s;
    const int y0 = std::max(0, int(std::floor(box.CenterY() - pad)));
    const int y1 = std::min(image.rows, int(std::ceil(box.CenterY() + pad)));
    Level level;
    MakeLevels(image, s, {k}, o_, wrap_, m_.cells_w, &level, y0, y1);
    const double cx = box.CenterX() / level.cell_x - 0.5 * m_.cells_w;
    const double cy = (box.CenterY() - level.y0) / level.cell_y - 0.5 * m_.cells_h;
    int c = int(std::lround(cx)), r = int(std::lround(cy));
    if (r < 0 || r + m_.cells_h > level.rows()) return std::nullopt;
    if (wrap_) {
      c = WrapIndex(c, level.cols());
    } else if (c < 0 || c + m_.cells_w > level.cols()) {
      return std::nullopt;
    }
    return Window(m_, level, r, c);
  }

  // A copy of the frame with part of the label hidden, as a tree trunk in front of it (a
  // vertical band, 20-45 % of the label's width) or furniture or a bush below (its lower
  // 25-50 %), behind a patch of the same rows taken 1.5-4 template widths to one side: the
  // scene's own texture (occluded_positives). `box` is the template's box (with context).
  cv::Mat Occluded(const cv::Mat& image, const Box& box, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u(0, 1);
    const Box label = WithoutContext(m_, box, 0);
    double x0, x1, y0, y1;
    if (rng() % 2 == 0) {
      const double w = (0.2 + 0.25 * u(rng)) * label.w;
      x0 = label.x - 0.5 * w + u(rng) * label.w;
      x1 = x0 + w;
      y0 = box.y - 0.5 * box.h;
      y1 = box.y + 1.5 * box.h;
    } else {
      const double h = (0.25 + 0.25 * u(rng)) * label.h;
      x0 = box.x - 0.25 * box.w;
      x1 = box.x + 1.25 * box.w;
      y0 = label.y + label.h - h;
      y1 = box.y + box.h + 0.5 * h;
    }
    const int r0 = std::clamp(int(std::floor(y0)), 0, image.rows), r1 = std::clamp(int(std::ceil(y1)), 0, image.rows);
    const int c0 = int(std::floor(x0)), c1 = std::max(c0 + 1, int(std::ceil(x1)));
    const int shift = int(std::lround((u(rng) < 0.5 ? -1 : 1) * (1.5 + 2.5 * u(rng)) * box.w));
    cv::Mat out = image.clone();
    if (r1 <= r0) return out;
    const cv::Mat patch = CropWrapped(image, c0 + shift, r0, c1 - c0, r1 - r0, wrap_);
    for (int c = c0; c < c1; ++c) {
      const int at = wrap_ ? WrapIndex(c, image.cols) : c;
      if (at >= 0 && at < image.cols) patch.col(c - c0).copyTo(out(cv::Range(r0, r1), cv::Range(at, at + 1)));
    }
    return out;
  }

  // Fits the row prior (centre row = a + b·height) to the labels, robustly.
  void FitPrior() {
    std::vector<Box> boxes;
    for (const auto& f : frames_) boxes.push_back(f.second);
    const RowPrior prior = FitRowPrior(boxes, o_.prior_min_tolerance);
    m_.prior_a = prior.a;
    m_.prior_b = prior.b;
    m_.prior_tolerance = prior.tolerance;
  }

  bool ReachesBelowCamera() const { return LabelReachesBelowCamera(m_.prior_b, m_.context); }

  bool FitsPrior(const Box& box) const {
    const auto [lo, hi] = CentreRange(m_, box.h, o_, 0);
    return box.CenterY() >= lo && box.CenterY() <= hi;
  }

  // The frame shrunk by a (area averaging: a far view), the box with it.
  static cv::Mat Shrunk(const cv::Mat& image, const Box& box, double a, Box* shrunk) {
    cv::Mat small;
    cv::resize(image, small, cv::Size(), a, a, cv::INTER_AREA);
    const double fx = double(small.cols) / image.cols, fy = double(small.rows) / image.rows;
    *shrunk = {box.x * fx, box.y * fy, box.w * fx, box.h * fy};
    return small;
  }

  // A training frame's positives: the label's window; the same in the frame compressed
  // horizontally by each stretch (oblique views) and shrunk by each augment scale (far views);
  // and in occluded copies (ReachesBelowCamera), each also shrunk by one of the augment scales.
  void AddPositives(const cv::Mat& image, const Box& box, size_t index, TrainSet* set) const {
    auto add = [&](const cv::Mat& im, const Box& b) {
      if (auto f = Positive(im, b)) set->Add(*f, 1);
    };
    add(image, box);
    for (double st : o_.stretch) {
      if (!(st > 1)) continue;
      cv::Mat narrow;
      cv::resize(image, narrow, cv::Size(int(std::lround(image.cols / st)), image.rows), 0, 0, cv::INTER_AREA);
      const double fx = double(narrow.cols) / image.cols;
      add(narrow, {box.x * fx, box.y, box.w * fx, box.h});
    }
    Box shrunk;
    for (double a : o_.augment_scales) add(Shrunk(image, box, a, &shrunk), shrunk);
    for (int n = 0; n < (ReachesBelowCamera() ? o_.occluded_positives : 0); ++n) {
      std::mt19937_64 rng(o_.random_seed * 104729 + index * 31 + size_t(n));
      const cv::Mat occluded = Occluded(image, box, rng);
      add(occluded, box);
      if (!o_.augment_scales.empty())
        add(Shrunk(occluded, box, o_.augment_scales[rng() % o_.augment_scales.size()], &shrunk), shrunk);
    }
  }

  void CollectInitial() {
    std::vector<TrainSet> per_frame(train_.size());
    Progress progress(Name() + ": positives", long(train_.size()), ProgressFor());
    ParallelFor(int(train_.size()), o_.threads, [&](int k) {
      const auto& [index, box] = train_[size_t(k)];
      const cv::Mat image = Load(index);
      const Pyramid p = PyramidOf(image);
      if (FitsPrior(box)) AddPositives(image, box, index, &per_frame[size_t(k)]);
      std::mt19937_64 rng(o_.random_seed * 7919 + index);
      for (int n = 0, tries = 0; !p.levels.empty() && n < o_.random_negatives && tries < 50 * o_.random_negatives;
           ++tries) {
        const Level& level = p.levels[rng() % p.levels.size()];
        if (!ModelUsesScale(m_, level.scale, o_)) continue;
        const auto [r0, r1] = WindowRows(m_, level, o_, image.rows);
        const int cols = wrap_ ? level.cols() : level.cols() - m_.cells_w + 1;
        if (r1 <= r0 || cols <= 0) continue;
        const int r = r0 + int(rng() % unsigned(r1 - r0)), c = int(rng() % unsigned(cols));
        if (IoU(WindowBox(m_, level, r, c, pano_width_), box, pano_width_) >= o_.negative_iou) continue;
        per_frame[size_t(k)].Add(Window(m_, level, r, c), -1);
        ++n;
      }
      progress.Advance();
    });
    for (const TrainSet& t : per_frame) {
      set_.x.insert(set_.x.end(), t.x.begin(), t.x.end());
      set_.y.insert(set_.y.end(), t.y.begin(), t.y.end());
    }
    m_.positives = std::count(set_.y.begin(), set_.y.end(), 1);
    if (m_.positives < 3)
      throw Error("landmark " + std::to_string(m_.id) + ": only " + std::to_string(m_.positives) +
                  " positive windows fit the image (labels too close to the image border?)");
  }

  void Fit() {
    LinearSvmOptions svm = o_.svm;
    svm.random_seed = o_.random_seed;
    const LinearSvm s = TrainLinearSvm(set_.x, dims_, set_.y, svm);
    m_.weights = s.w;
    m_.bias = s.b;
    m_.negatives = long(set_.y.size()) - m_.positives;
  }

  void MineHard(int round) {
    std::vector<size_t> order(train_.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::mt19937_64 rng(o_.random_seed + 101 * (round + 1));
    std::shuffle(order.begin(), order.end(), rng);
    order.resize(std::min(order.size(), size_t(o_.mining_frames)));
    std::vector<TrainSet> per_frame(order.size());
    Progress progress(Name() + ": hard negatives " + std::to_string(round + 1),
                      long(order.size()), ProgressFor());
    ParallelFor(int(order.size()), o_.threads, [&](int k) {
      const auto& [index, box] = train_[order[size_t(k)]];
      // Odd rounds with the boards shown (options.anchor_boards.mine_shown): the board itself is
      // a negative, for `slowmark map`, which searches the mapping run as recorded.
      const bool shown = o_.anchor_boards.mine_shown && round % 2 == 1;
      const cv::Mat image = shown ? rec_.LoadImage(index) : Load(index);
      const Pyramid p = PyramidOf(image);
      struct Hit {
        float score;
        const Level* level;
        int r, c;
        Box box;
      };
      std::vector<Hit> hits;
      for (const Level& level : p.levels) {
        if (!ModelUsesScale(m_, level.scale, o_)) continue;
        Scan(m_, level, wrap_, o_, image.rows, [&](int r, int c, float s) {
          if (s > -1.0f) hits.push_back({s, &level, r, c, {}});
        });
      }
      std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.score > b.score; });
      std::vector<Box> chosen;
      for (Hit& h : hits) {
        if (int(chosen.size()) >= o_.hard_per_frame) break;
        h.box = WindowBox(m_, *h.level, h.r, h.c, pano_width_);
        if (IoU(h.box, box, pano_width_) >= o_.negative_iou) continue;
        bool near = false;
        for (const Box& b : chosen) near = near || IoU(b, h.box, pano_width_) > 0.5;
        if (near) continue;
        chosen.push_back(h.box);
        per_frame[size_t(k)].Add(Window(m_, *h.level, h.r, h.c), -1);
      }
      progress.Advance();
    });
    for (const TrainSet& t : per_frame) {
      set_.x.insert(set_.x.end(), t.x.begin(), t.x.end());
      set_.y.insert(set_.y.end(), t.y.begin(), t.y.end());
    }
  }

  void Calibrate() {
    // Held-out frames; the trained-on ones only when there are none (fewer than validation_every).
    std::vector<std::pair<size_t, Box>> frames = validation_;
    frames.insert(frames.end(), more_held_out_.begin(), more_held_out_.end());
    if (frames.empty()) frames = train_;
    std::vector<double> best_score(frames.size()), false_score(frames.size());
    std::vector<char> correct(frames.size());
    Progress progress(Name() + ": calibration", long(frames.size()), ProgressFor());
    ParallelFor(int(frames.size()), o_.threads, [&](int k) {
      const auto& [index, box] = frames[size_t(k)];
      const cv::Mat image = Load(index);
      const Pyramid p = PyramidOf(image, LevelSet::kSearch);
      const Best best = BestWindow(m_, p, o_, pano_width_, image.rows);
      const Best wrong = BestWindow(m_, p, o_, pano_width_, image.rows, &box);
      best_score[size_t(k)] = best.score;
      correct[size_t(k)] = best.found && Matches(RefineBox(m_, image, best, o_, pano_width_), box);
      false_score[size_t(k)] = wrong.found ? wrong.score : -1e30;
      progress.Advance();
    });
    std::vector<double> sorted = false_score;
    std::sort(sorted.begin(), sorted.end());
    const size_t q = std::min(sorted.size() - 1, size_t(std::floor(o_.threshold_quantile * double(sorted.size() - 1) + 0.5)));
    m_.threshold = sorted[q];
    long accepted = 0, accepted_correct = 0;
    for (size_t k = 0; k < frames.size(); ++k) {
      if (best_score[k] < m_.threshold) continue;
      ++accepted;
      accepted_correct += correct[k];
    }
    m_.validation_frames = long(frames.size());
    m_.validation_recall = double(accepted_correct) / double(frames.size());
    m_.validation_precision = accepted ? double(accepted_correct) / double(accepted) : 0.0;
    // The selection score's unit: how far the false windows' quantile lies above their median.
    const double spread = std::max(1e-6, m_.threshold - sorted[sorted.size() / 2]);
    std::vector<double> margins;
    for (size_t k = 0; k < frames.size(); ++k) margins.push_back(Margin(best_score[k], correct[k], spread));
    FarValidation(frames, spread, &margins);
    long far_correct = 0;
    double sum = 0;
    for (double v : margins) far_correct += v >= 0, sum += v;
    m_.far_recall = double(far_correct) / double(margins.size());
    m_.far_score = sum / double(margins.size());
  }

  // A validation sample's margin: (score - threshold) / spread, clamped to [-1, 1], for a best box
  // that meets the label; -1 for one that misses it.
  double Margin(double score, bool correct, double spread) const {
    return correct ? std::clamp((score - m_.threshold) / spread, -1.0, 1.0) : -1.0;
  }

  // A template box matches a label (both with context) when the boxes without it meet at IoU >= 0.5.
  bool Matches(const Box& found, const Box& label) const {
    return IoU(WithoutContext(m_, found, pano_width_), WithoutContext(m_, label, pano_width_), pano_width_) >= 0.5;
  }

  // A far view of the frame: scaled by a (area averaging, as the augmented positives) about the
  // row prior's horizon row (a box of height 0), so that a box's centre row still follows the
  // prior, in a canvas of the frame's height (rows beyond the copy repeat its edge rows); the
  // box scaled with it.
  cv::Mat FarCopy(const cv::Mat& image, double a, const Box& box, Box* scaled) const {
    cv::Mat small, canvas;
    cv::resize(image, small, cv::Size(), a, a, cv::INTER_AREA);
    const double fx = double(small.cols) / image.cols, fy = double(small.rows) / image.rows;
    const int top = std::clamp(int(std::lround(m_.prior_a * (1 - fy))), 0, image.rows - small.rows);
    cv::copyMakeBorder(small, canvas, top, image.rows - small.rows - top, 0, 0, cv::BORDER_REPLICATE);
    *scaled = {box.x * fx, box.y * fy + top, box.w * fx, box.h * fy};
    return canvas;
  }

  // Appends the margins of the frames' far copies at far_validation_scales.
  void FarValidation(const std::vector<std::pair<size_t, Box>>& frames, double spread,
                     std::vector<double>* margins) const {
    if (o_.far_validation_scales.empty()) return;
    const size_t n = o_.far_validation_scales.size();
    std::vector<double> far(frames.size() * n, -1.0);
    Progress progress(Name() + ": far validation", long(frames.size()), ProgressFor());
    ParallelFor(int(frames.size()), o_.threads, [&](int k) {
      const auto& [index, box] = frames[size_t(k)];
      const cv::Mat image = Load(index);
      for (size_t i = 0; i < n; ++i) {
        Box sbox;
        const cv::Mat small = FarCopy(image, o_.far_validation_scales[i], box, &sbox);
        Pyramid p;
        MakePyramid(small, ScalesFor({m_}, o_, small.rows), o_, wrap_, {&m_}, LevelSet::kSearch, p);
        const double width = wrap_ ? small.cols : 0.0;
        const Best best = BestWindow(m_, p, o_, width, small.rows);
        if (!best.found) continue;
        const Box b = RefineBox(m_, small, best, o_, width);
        const bool ok = IoU(WithoutContext(m_, b, width), WithoutContext(m_, sbox, width), width) >= 0.5;
        far[size_t(k) * n + i] = Margin(best.score, ok, spread);
      }
      progress.Advance();
    });
    margins->insert(margins->end(), far.begin(), far.end());
  }

  std::string Name() const {
    std::string name = "train landmark " + std::to_string(m_.id);
    if (o_.contexts.size() > 1) {
      name += " (context " + FormatNumber(m_.context);
      if (m_.context_width != m_.context) name += " x " + FormatNumber(m_.context_width) + " wide";
      name += ")";
    }
    return name;
  }

  ProgressOptions ProgressFor() const {
    ProgressOptions p = DefaultProgressOptions();
    if (o_.quiet) p.quiet = true;
    return p;
  }

  const Recording& rec_;
  const DetectorOptions& o_;
  LandmarkModel m_;
  std::vector<std::pair<size_t, Box>> frames_, more_held_out_, train_, validation_;
  const AnchorBoards& boards_;
  bool wrap_ = false;
  double pano_width_ = 0;
  int dims_ = 0;
  TrainSet set_;
};

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Labelled frames not taken for training (taken[k] = 0), evenly spread, that bring the
// calibration set (with the held-out validation frames of the n taken) up to calibration_frames.
std::vector<std::pair<size_t, Box>> MoreHeldOut(const std::vector<std::pair<size_t, Box>>& frames,
                                                const std::vector<char>& taken, size_t n, const DetectorOptions& o) {
  std::vector<std::pair<size_t, Box>> rest, out;
  for (size_t k = 0; k < frames.size(); ++k)
    if (!taken[k]) rest.push_back(frames[k]);
  const size_t held = n / size_t(o.validation_every);
  const size_t want = std::min(rest.size(), size_t(std::max(0, o.calibration_frames - int(held))));
  for (size_t k = 0; k < want; ++k) out.push_back(rest[k * rest.size() / want]);
  return out;
}

}  // namespace

int TemplateCells(std::vector<double> box_areas, const DetectorOptions& options) {
  SLOWMARK_CHECK(!box_areas.empty()) << "no training boxes";
  std::sort(box_areas.begin(), box_areas.end());
  const double q25 = box_areas[box_areas.size() / 4];
  const double cells = std::round(q25 / (options.template_cell_px * options.template_cell_px));
  return int(std::clamp(cells, double(options.template_cells), double(options.max_template_cells)));
}

namespace {

// One landmark's model with the given context, from its labelled frames (recording index, box).
LandmarkModel TrainLandmark(const Recording& recording, int id, const std::string& name,
                            std::vector<std::pair<size_t, Box>> frames, double context, double context_width,
                            const DetectorOptions& options, const AnchorBoards& boards, long* train_frames) {
  LandmarkModel m;
  m.id = id;
  m.name = name;
  m.context = context;
  m.context_width = context_width;
  std::vector<double> aspects, heights, areas;
  for (auto& f : frames) {
    m.view_w = std::max(m.view_w, f.second.w);
    m.view_h = std::max(m.view_h, f.second.h);
    f.second = WithContext(m, f.second, 0);  // from here on the template's box: the label with its context
    aspects.push_back(f.second.w / f.second.h);
    heights.push_back(f.second.h);
    areas.push_back(f.second.w * f.second.h);
  }
  m.max_box_w = m.view_w;
  const double aspect = Median(aspects);
  const int cells = TemplateCells(areas, options);
  m.cells_h = std::max(options.min_template_side, int(std::lround(std::sqrt(cells / aspect))));
  m.cells_w = std::max(options.min_template_side, int(std::lround(cells / double(m.cells_h))));
  m.min_box_h = *std::min_element(heights.begin(), heights.end());
  m.max_box_h = *std::max_element(heights.begin(), heights.end());
  // Evenly subsample the labelled frames.
  std::vector<std::pair<size_t, Box>> used;
  const size_t n = std::min(frames.size(), size_t(options.max_positive_frames));
  std::vector<char> taken(frames.size(), 0);
  for (size_t k = 0; k < n; ++k) {
    used.push_back(frames[k * frames.size() / n]);
    taken[k * frames.size() / n] = 1;
  }
  *train_frames = long(used.size() - used.size() / size_t(options.validation_every));
  ModelTrainer trainer(recording, options, m, used, MoreHeldOut(frames, taken, n, options), boards);
  return trainer.Train();
}

}  // namespace

LandmarkDetector TrainDetector(const Recording& recording, const std::vector<LabelRow>& labels,
                               const std::vector<LandmarkSpec>& specs, const DetectorOptions& options,
                               TrainReport* report, const std::vector<AnchorRow>& anchors) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  if (labels.empty()) throw Error("train: the label set is empty (no labels to learn from)");
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<int, std::vector<std::pair<size_t, Box>>> by_landmark;
  for (const LabelRow& l : labels) {
    const auto it = index_of.find(l.frame);
    if (it == index_of.end())
      throw Error("train: labels name frame " + std::to_string(l.frame) + ", which the recording " +
                  recording.dir.string() + " does not have");
    by_landmark[l.landmark].push_back({it->second, l.box});
  }
  TrainReport r;
  const AnchorBoards boards = options.anchor_boards.hide ? AnchorBoards(recording, labels, specs, anchors, options.anchor_boards)
                                                         : AnchorBoards();
  r.board_frames = boards.FrameCount();
  std::vector<LandmarkModel> models;
  for (const auto& [id, frames] : by_landmark) {
    if (frames.size() < 5)
      throw Error("train: landmark " + std::to_string(id) + " has only " + std::to_string(frames.size()) +
                  " labelled frames (need at least 5)");
    std::string name;
    for (const LandmarkSpec& s : specs)
      if (s.id == id) name = s.name;
    // One model per candidate context; the best far validation score wins (ties: the smaller).
    std::vector<std::pair<double, double>> candidates;  // context, width
    for (size_t c = 0; c < options.contexts.size(); ++c)
      candidates.push_back({options.contexts[c], options.context_widths.empty() ? options.contexts[c] : options.context_widths[c]});
    if (options.context_above_camera > 0) {
      std::vector<Box> boxes;
      for (const auto& f : frames) boxes.push_back(f.second);
      if (!LabelReachesBelowCamera(FitRowPrior(boxes, options.prior_min_tolerance).b, 1.0))
        candidates = {{options.context_above_camera, options.context_above_camera}};
    }
    std::optional<LandmarkModel> best;
    long train_frames = 0;
    for (const auto& [context, width] : candidates) {
      LandmarkModel m = TrainLandmark(recording, id, name, frames, context, width, options, boards, &train_frames);
      if (report) r.contexts_tried[id].push_back({context, width, m.far_score});
      if (!best || m.far_score > best->far_score) best = std::move(m);
    }
    models.push_back(std::move(*best));
    r.landmarks.push_back(id);
    r.train_frames.push_back(train_frames);
    r.validation_frames.push_back(models.back().validation_frames);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = r;
  return LandmarkDetector(options, recording.info.camera, std::move(models));
}

std::string TrainReport::BriefReport(const LandmarkDetector& detector) const {
  std::ostringstream out;
  out << std::setprecision(6);
  for (const LandmarkModel& m : detector.models()) {
    out << "landmark " << m.id << ": template " << m.cells_w << "x" << m.cells_h << " cells, " << m.positives
        << " positives, " << m.negatives << " negatives, threshold " << m.threshold << "; validation ("
        << m.validation_frames << " frames): recall " << m.validation_recall << ", precision "
        << m.validation_precision << ", far recall " << m.far_recall << "; context " << m.context;
    if (m.context_width != m.context) out << " (width " << FormatNumber(m.context_width) << ")";
    const auto tried = contexts_tried.find(m.id);
    if (tried != contexts_tried.end() && tried->second.size() >= 2) {  // " (far scores: 1 0.41, 1.25 0.44, ...)"
      out << " (far scores:" << std::setprecision(3);
      for (const ContextTried& c : tried->second) {
        out << " " << c.height;
        if (c.width != c.height) out << "x" << c.width << "w";
        out << " " << c.far_score;
      }
      out << ")" << std::setprecision(6);
    }
    out << "\n";
  }
  for (const LandmarkModel& m : detector.models())
    out << TrainVerdict(m.validation_frames, m.validation_recall, m.validation_precision).Line("train", m.id, m.name)
        << "\n";
  if (board_frames > 0) out << "anchor boards hidden in " << board_frames << " frames\n";
  return out.str();
}

}  // namespace slowmark
