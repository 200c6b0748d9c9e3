#include "landmarks/hog.h"

#include <algorithm>
#include <cmath>

#include "core/cpu_dispatch.h"
#include "core/error.h"

namespace slowmark {
namespace {

constexpr int kPadCells = 2;  // cells of padding per side (gradients + block normalization)

// Unit vectors of the 9 contrast-insensitive orientations (0..160 degrees).
struct Orientations {
  float ux[9], uy[9];
  Orientations() {
    for (int o = 0; o < 9; ++o) {
      ux[o] = float(std::cos(o * M_PI / 9));
      uy[o] = float(std::sin(o * M_PI / 9));
    }
  }
};

// The image padded left and right by `pad` columns: wrapped copies (panorama) or replicated.
cv::Mat PadColumns(const cv::Mat& image, int pad, bool wrap_x) {
  cv::Mat out;
  if (wrap_x && pad <= image.cols) {
    cv::hconcat(std::vector<cv::Mat>{image.colRange(image.cols - pad, image.cols), image, image.colRange(0, pad)}, out);
  } else {
    cv::copyMakeBorder(image, out, 0, 0, pad, pad, cv::BORDER_REPLICATE);
  }
  return out;
}

// Orientation bin (0..17) and magnitude of every integer gradient (gx, gy) in [-255, 255]²,
// tabulated once (the same arithmetic as the per-pixel search it replaces, so the features
// are unchanged): the 9 unit vectors' largest |dot product| picks the bin, its sign the half.
struct GradientTable {
  static constexpr int kSide = 511;
  std::vector<unsigned char> bin;
  std::vector<float> magnitude;
  GradientTable() : bin(size_t(kSide) * kSide), magnitude(size_t(kSide) * kSide) {
    static const Orientations kO;
    for (int gy = -255; gy <= 255; ++gy)
      for (int gx = -255; gx <= 255; ++gx) {
        const float dx = float(gx), dy = float(gy);
        float best_dot = 0;
        int b = 0;
        for (int o = 0; o < 9; ++o) {
          const float d = kO.ux[o] * dx + kO.uy[o] * dy;
          if (d > best_dot) {
            best_dot = d;
            b = o;
          } else if (-d > best_dot) {
            best_dot = -d;
            b = o + 9;
          }
        }
        const size_t i = size_t(gy + 255) * kSide + size_t(gx + 255);
        bin[i] = (unsigned char)b;
        magnitude[i] = std::sqrt(dx * dx + dy * dy);
      }
  }
};

// Orientation bin (0..17, 255 = no gradient) and magnitude of every pixel of `image` (the
// colour channel with the largest gradient). Row 0, the last row and the outer columns get no
// gradient. The buffers are reused.
SLOWMARK_AVX2_CLONES void PixelGradients(const cv::Mat& image, std::vector<unsigned char>& bins, std::vector<float>& mags) {
  static const GradientTable kTable;
  const int channels = image.channels();
  const int height = image.rows, width = image.cols;
  bins.assign(size_t(height) * width, 255);
  mags.resize(size_t(height) * width);
  for (int y = 1; y < height - 1; ++y) {
    const uchar* up = image.ptr<uchar>(y - 1);
    const uchar* mid = image.ptr<uchar>(y);
    const uchar* down = image.ptr<uchar>(y + 1);
    unsigned char* bin_row = bins.data() + size_t(y) * width;
    float* mag_row = mags.data() + size_t(y) * width;
    for (int x = 1; x < width - 1; ++x) {
      int best = -1, dx = 0, dy = 0;
      for (int ch = 0; ch < channels; ++ch) {
        const int gx = int(mid[(x + 1) * channels + ch]) - int(mid[(x - 1) * channels + ch]);
        const int gy = int(down[x * channels + ch]) - int(up[x * channels + ch]);
        const int m = gx * gx + gy * gy;
        if (m > best) {
          best = m;
          dx = gx;
          dy = gy;
        }
      }
      if (best <= 0) continue;
      const size_t t = size_t(dy + 255) * GradientTable::kSide + size_t(dx + 255);
      bin_row[x] = kTable.bin[t];
      mag_row[x] = kTable.magnitude[t];
    }
  }
}

// 18-bin histograms per cell (cell_h rows high, cell_w px wide, possibly fractional, the
// first cell starting at column x0 of the gradient image), with bilinear spatial
// interpolation. `hist` is reused between calls (no fresh pages per pyramid level).
SLOWMARK_AVX2_CLONES void CellHistograms(const std::vector<unsigned char>& bins, const std::vector<float>& mags, int width, int height,
                    int cell_h, double cell_w, double x0, int rows, int cols, std::vector<float>& hist) {
  hist.assign(size_t(rows) * cols * 18, 0.f);
  const float inv_w = float(1.0 / cell_w);
  for (int y = 1; y < height - 1; ++y) {
    const unsigned char* bin_row = bins.data() + size_t(y) * width;
    const float* mag_row = mags.data() + size_t(y) * width;
    const float yp = (y + 0.5f) / cell_h - 0.5f;
    const int iy = int(std::floor(yp));
    const float vy1 = yp - iy, vy0 = 1 - vy1;
    const bool row0 = iy >= 0 && iy < rows, row1 = iy + 1 >= 0 && iy + 1 < rows;
    float* h0 = hist.data() + size_t(std::max(iy, 0)) * cols * 18;
    float* h1 = hist.data() + size_t(std::min(iy + 1, rows - 1)) * cols * 18;
    for (int x = 1; x < width - 1; ++x) {
      const int bin = bin_row[x];
      if (bin == 255) continue;
      const float magnitude = mag_row[x];
      const float xp = float((x - x0 + 0.5) * inv_w) - 0.5f;
      const int ix = int(std::floor(xp));
      const float vx1 = xp - ix, vx0 = 1 - vx1;
      if (ix >= 0 && ix < cols) {
        if (row0) h0[size_t(ix) * 18 + bin] += vy0 * vx0 * magnitude;
        if (row1) h1[size_t(ix) * 18 + bin] += vy1 * vx0 * magnitude;
      }
      if (ix + 1 >= 0 && ix + 1 < cols) {
        if (row0) h0[size_t(ix + 1) * 18 + bin] += vy0 * vx1 * magnitude;
        if (row1) h1[size_t(ix + 1) * 18 + bin] += vy1 * vx1 * magnitude;
      }
    }
  }
}

// Block normalization of the histograms (rows × (out_cols + 2 kPadCells) cells) into `map`.
// Each 2 × 2-cell block's inverse norm is computed once and shared by its four cells.
SLOWMARK_AVX2_CLONES void Normalize(const std::vector<float>& hist, int rows, int out_cols, HogLayout layout,
                                    HogMap& map) {
  const int cols = out_cols + 2 * kPadCells;
  thread_local std::vector<float> energy, inv_norm;
  // Gradient energy per cell (contrast-insensitive), for the block norms.
  energy.assign(size_t(rows) * cols, 0.f);
  for (size_t i = 0; i < energy.size(); ++i) {
    const float* h = &hist[i * 18];
    float e = 0;
    for (int o = 0; o < 9; ++o) e += (h[o] + h[o + 9]) * (h[o] + h[o + 9]);
    energy[i] = e;
  }
  auto E = [&](int r, int c) {
    r = std::clamp(r, 0, rows - 1);
    c = std::clamp(c, 0, cols - 1);
    return energy[size_t(r) * cols + c];
  };
  // Block (br, bc) covers cells (br - 1 .. br, bc - 1 .. bc), br in 0..rows, bc in 0..cols.
  constexpr float kEps = 1e-4f;
  const int bcols = cols + 1;
  inv_norm.resize(size_t(rows + 1) * bcols);
  for (int br = 0; br <= rows; ++br)
    for (int bc = 0; bc < bcols; ++bc)
      inv_norm[size_t(br) * bcols + bc] =
          1.f / std::sqrt(E(br - 1, bc - 1) + E(br, bc - 1) + E(br - 1, bc) + E(br, bc) + kEps);
  map.rows = rows;
  map.cols = out_cols;
  map.stride = layout.stride;
  map.ext_cols = out_cols + layout.extra_cols;
  map.data.resize(size_t(rows) * map.ext_cols * map.stride);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < out_cols; ++c) {
      const int pc = c + kPadCells;
      // The blocks around cell (r, pc), in the order (dr, dc) = (-1,-1), (-1,0), (0,-1), (0,0).
      const float n[4] = {inv_norm[size_t(r) * bcols + pc], inv_norm[size_t(r) * bcols + pc + 1],
                          inv_norm[size_t(r + 1) * bcols + pc], inv_norm[size_t(r + 1) * bcols + pc + 1]};
      const float* h = &hist[(size_t(r) * cols + pc) * 18];
      float* f = map.At(r, c);
      // The 18 contrast-sensitive and 9 insensitive values side by side, padded to 32 floats:
      // every loop below is a few full AVX vectors. The texture sums (over the 18 sensitive
      // values of a block) are taken as a short tree, not a chain of 18 dependent adds.
      alignas(32) float x[32], acc[32] = {0};
      for (int o = 0; o < 18; ++o) x[o] = h[o];
      for (int o = 0; o < 9; ++o) x[18 + o] = h[o] + h[o + 9];
      for (int o = 27; o < 32; ++o) x[o] = 0;
      for (int b = 0; b < 4; ++b) {
        alignas(32) float v[32];
        for (int o = 0; o < 32; ++o) v[o] = std::min(x[o] * n[b], 0.2f);
        for (int o = 0; o < 32; ++o) acc[o] += v[o];
        float t[8];
        for (int o = 0; o < 8; ++o) t[o] = v[o] + v[o + 8];
        f[27 + b] = 0.2357f * ((((t[0] + t[4]) + (t[1] + t[5])) + ((t[2] + t[6]) + (t[3] + t[7]))) + (v[16] + v[17]));
      }
      for (int o = 0; o < 27; ++o) f[o] = 0.5f * acc[o];
    }
}

}  // namespace

HogMap ComputeHog(const cv::Mat& image, int cell, bool wrap_x) {
  HogMap map;
  ComputeHog(image, cell, wrap_x, &map);
  return map;
}

void ComputeHog(const cv::Mat& image, int cell, bool wrap_x, HogMap* out) {
  SLOWMARK_CHECK(cell >= 2) << cell;
  SLOWMARK_CHECK(image.cols >= cell) << "image smaller than a cell";
  std::vector<HogMap> maps(1);
  std::swap(maps[0], *out);
  ComputeHogMaps(image.colRange(0, image.cols / cell * cell), cell, wrap_x, {image.cols / cell}, &maps);
  std::swap(maps[0], *out);
}

void ComputeHogMaps(const cv::Mat& image, int cell, bool wrap_x, const std::vector<int>& cols, std::vector<HogMap>* out,
                    HogLayout layout) {
  SLOWMARK_CHECK(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3)) << "8-bit grey or BGR";
  SLOWMARK_CHECK(layout.stride >= kHogDims && layout.extra_cols >= 0) << "HOG layout";
  SLOWMARK_CHECK(cell >= 2) << cell;
  const int out_rows = image.rows / cell;
  SLOWMARK_CHECK(out_rows >= 1 && image.cols >= cell) << "image smaller than a cell";
  for (int c : cols) SLOWMARK_CHECK(c >= 1 && c >= image.cols / cell) << "cells across: " << c;
  const cv::Mat cropped = image.rowRange(0, out_rows * cell);
  const int pad = kPadCells * cell;
  const cv::Mat padded = PadColumns(cropped, pad, wrap_x);
  thread_local std::vector<unsigned char> bins;
  thread_local std::vector<float> mags, hist;
  PixelGradients(padded, bins, mags);
  if (out->size() < cols.size()) out->resize(cols.size());  // never shrinks: the maps' buffers are reused
  for (size_t i = 0; i < cols.size(); ++i) {
    const double cell_w = double(image.cols) / cols[i];
    CellHistograms(bins, mags, padded.cols, padded.rows, cell, cell_w, pad - kPadCells * cell_w,
                   out_rows, cols[i] + 2 * kPadCells, hist);
    Normalize(hist, out_rows, cols[i], layout, (*out)[i]);
  }
}

void FillExtension(HogMap* map) {
  for (int r = 0; r < map->rows; ++r)
    for (int c = map->cols; c < map->ext_cols; ++c) {
      const float* from = map->At(r, c % map->cols);
      std::copy(from, from + map->stride, map->At(r, c));
    }
}

std::vector<float> HogWindow(const HogMap& map, int r0, int c0, int rows, int cols, bool wrap_x) {
  SLOWMARK_CHECK(r0 >= 0 && r0 + rows <= map.rows) << "window rows outside the map";
  SLOWMARK_CHECK(wrap_x || (c0 >= 0 && c0 + cols <= map.cols)) << "window columns outside the map";
  std::vector<float> out;
  out.reserve(size_t(rows) * cols * kHogDims);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int cc = wrap_x ? ((c0 + c) % map.cols + map.cols) % map.cols : c0 + c;
      const float* f = map.At(r0 + r, cc);
      out.insert(out.end(), f, f + kHogDims);
    }
  return out;
}

}  // namespace slowmark
