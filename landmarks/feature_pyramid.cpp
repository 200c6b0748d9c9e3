#include "landmarks/feature_pyramid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

namespace slowmark::detector {

int CellDims(const DetectorOptions& o) { return kHogDims + (o.pyramid.colour ? kColourDims : 0); }

int LevelCell(double scale, int cell) { return scale < 1 && cell % 2 == 0 && cell >= 4 ? cell / 2 : cell; }

namespace {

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

// The third colour value of each of a row's cells (cells: their S = b + g + r + 3) as S / (S + the
// mean S of the cells within ±half of it, wrapped around a panorama, clamped otherwise). One
// pass of prefix sums: O(cells) whatever `half`.
void RelativeBrightness(const std::vector<float>& sums, int half, bool wrap, float* row, int stride) {
  const long n = long(sums.size());
  thread_local std::vector<double> prefix;  // prefix[i] = Σ sums[0, i)
  prefix.resize(size_t(n) + 1);
  prefix[0] = 0;
  for (long i = 0; i < n; ++i) prefix[size_t(i + 1)] = prefix[size_t(i)] + sums[size_t(i)];
  // Σ of sums[j mod n] over j in [0, i), for any integer i (the row repeated around the seam).
  const auto wrapped = [&](long i) {
    const long q = (i >= 0 ? i : i - n + 1) / n;
    return double(q) * prefix[size_t(n)] + prefix[size_t(i - q * n)];
  };
  for (long c = 0; c < n; ++c) {
    double total;
    long count;
    if (wrap) {
      total = wrapped(c + half + 1) - wrapped(c - half);
      count = 2 * long(half) + 1;
    } else {
      const long lo = std::max(0L, c - half), hi = std::min(n - 1, c + long(half));
      total = prefix[size_t(hi + 1)] - prefix[size_t(lo)];
      count = hi - lo + 1;
    }
    const double s = sums[size_t(c)];
    row[size_t(c) * size_t(stride) + kHogDims + 2] = float(s / (s + total / double(count)));
  }
}

// Writes the 3 colour values of every cell of `map` (cells of width / map.cols px, possibly
// fractional, `cell` rows) after its HOG values: b / (b + g + r + 3), r / (b + g + r + 3) and
// (b + g + r + 3) / 768 of the cell's mean colour, or with `relative` RelativeBrightness. The
// means are area means (a partly covered column counts by its covered part) rounded to
// integers: what cv::resize INTER_AREA gives.
void FillColour(const std::vector<int>& prefix, int width, int channels, int cell, bool relative, bool wrap,
                HogMap& map) {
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
  thread_local std::vector<float> sums;
  sums.resize(size_t(map.cols));
  // relative: the brightness of a cell against its row's cells within ±4 cell heights (original
  // px), S / (S + their mean S): 0.5 where the cell is as bright as its surroundings, whatever
  // the light's level.
  const int half = std::max(1, int(std::lround(4 * cell / cell_w)));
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
      sums[size_t(c)] = sum;
    }
    if (relative) RelativeBrightness(sums, half, wrap, map.At(r, 0), map.stride);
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

}  // namespace

void MakeLevels(const cv::Mat& full, double scale, const std::vector<double>& stretches, const DetectorOptions& o,
                bool wrap, int max_tw, Level* levels, int y0, int y1) {
  if (y1 <= y0) {
    y0 = 0;
    y1 = full.rows;
  }
  const int cell = LevelCell(scale, o.pyramid.cell);
  const double f = double(cell) / (o.pyramid.cell * scale);  // level px per original px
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
  if (o.pyramid.colour) CellRowPrefix(src, cell, maps[0].rows, prefix);
  for (size_t i = 0; i < stretches.size(); ++i) {
    Level& level = levels[i];
    std::swap(maps[i], level.map);
    level.scale = scale;
    level.y0 = j0 * px;
    level.cell_x = double(full.cols) / cols[i];
    level.cell_y = cell * px;
    level.stretch = level.cell_y / level.cell_x;
    if (o.pyramid.colour) FillColour(prefix, src.cols, src.channels(), cell, o.pyramid.relative_brightness, wrap, level.map);
    FillExtension(&level.map);
  }
}

std::vector<double> StretchesAt(double scale, const DetectorOptions& o, LevelSet set) {
  const long i = std::lround(std::log(scale / o.pyramid.min_level_scale) / std::log(o.pyramid.scale_step));
  std::vector<double> out = {1.0};
  if (i % o.pyramid.stretch_scale_every != 0) return out;
  for (double k : o.pyramid.stretch)
    if (k > 1 && o.pyramid.cell * scale / k >= o.pyramid.min_stretched_cell && (set == LevelSet::kTraining || k <= o.pyramid.max_search_stretch))
      out.push_back(k);
  return out;
}

double SmallestAugment(const DetectorOptions& o) {
  double a = 1;
  for (double s : o.positives.augment_scales) a = std::min(a, s);
  return a;
}

bool ModelUsesScale(const LandmarkModel& m, double scale, const DetectorOptions& o) {
  const double h = m.cells_h * o.pyramid.cell * scale;  // approximately the template height in px
  const double slack = std::sqrt(o.pyramid.scale_step);
  return h >= m.min_box_h * SmallestAugment(o) * o.pyramid.min_scale_factor / slack &&
         h <= m.max_box_h * o.pyramid.max_scale_factor * slack;
}

std::pair<double, double> CentreRange(const LandmarkModel& m, double h, const DetectorOptions& o, int image_rows) {
  if (!o.row_prior.enabled || !(m.prior_tolerance > 0)) return {-1e9, 1e9};
  const double c = m.prior_a + m.prior_b * h, tol = m.prior_tolerance + o.row_prior.tolerance_fraction * h;
  (void)image_rows;
  return {c - tol, c + tol};
}

std::pair<int, int> RowBand(const LandmarkModel& m, double scale, const DetectorOptions& o, int image_rows) {
  const double h = m.cells_h * o.pyramid.cell * scale;
  const auto [lo, hi] = CentreRange(m, h, o, image_rows);
  const double pad = 2 * o.pyramid.cell * scale + 2;
  const int y0 = std::max(0, int(std::floor(lo - h / 2 - pad)));
  const int y1 = std::min(image_rows, int(std::ceil(hi + h / 2 + pad)));
  return {y0, y1};
}

std::vector<double> ScalesFor(const std::vector<LandmarkModel>& models, const DetectorOptions& o, int image_height) {
  double lo = 1e30, hi = 0;
  for (const LandmarkModel& m : models) {
    lo = std::min(lo, m.min_box_h * SmallestAugment(o) * o.pyramid.min_scale_factor / (m.cells_h * o.pyramid.cell));
    hi = std::max(hi, std::min(m.max_box_h * o.pyramid.max_scale_factor / (m.cells_h * o.pyramid.cell),
                               double(image_height) / (m.cells_h * o.pyramid.cell)));
  }
  lo = std::max(lo, o.pyramid.min_level_scale);
  std::vector<double> scales;
  for (double s = lo; s <= hi * 1.0001; s *= o.pyramid.scale_step) scales.push_back(s);
  if (scales.empty()) scales.push_back(std::max(o.pyramid.min_level_scale, std::min(1.0, hi)));
  return scales;
}

void MakePyramid(const cv::Mat& image, const std::vector<double>& scales, const DetectorOptions& o, bool wrap,
                 const std::vector<const LandmarkModel*>& models, LevelSet set, Pyramid& p) {
  int max_tw = 1;
  for (const LandmarkModel* m : models) max_tw = std::max(max_tw, m->cells_w);
  std::vector<std::pair<double, std::pair<int, int>>> wanted;
  for (double s : scales) {
    if (image.rows / s < o.pyramid.cell * 2 || image.cols / s < o.pyramid.cell * 2) continue;
    int y0 = image.rows, y1 = 0;
    for (const LandmarkModel* m : models) {
      if (!ModelUsesScale(*m, s, o)) continue;
      const auto [a, b] = RowBand(*m, s, o, image.rows);
      if (b - a < m->cells_h * o.pyramid.cell * s) continue;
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

}  // namespace slowmark::detector
