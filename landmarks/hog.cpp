#include "landmarks/hog.h"

#include <algorithm>
#include <cmath>

#include "core/cpu_dispatch.h"
#include "core/error.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SLOWMARK_HOG_AVX2 1
#endif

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

// Orientation bin (0..17) of every integer gradient (gx, gy) in [-255, 255]², tabulated once
// (the same arithmetic as the per-pixel search it replaces, so the features are unchanged): the
// 9 unit vectors' largest |dot product| picks the bin, its sign the half. 255 KiB: it stays in
// L2; the magnitude is computed (a table of it, 1 MiB, missed the cache on every pixel).
struct GradientTable {
  static constexpr int kSide = 511;
  std::vector<unsigned char> bin;
  GradientTable() : bin(size_t(kSide) * kSide) {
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
        bin[size_t(gy + 255) * kSide + size_t(gx + 255)] = (unsigned char)b;
      }
  }
};

// Per pixel of one row (x in [1, width − 1)): the gradient (dx, dy) of the channel with the
// largest squared magnitude m (the first channel on ties). Planar rows (u: above, c: at, d:
// below, one per channel) and __restrict: the loop is branch-free over contiguous bytes and the
// compiler vectorizes it (the interleaved form, with 3 channels in one row, it did not).
inline void RowGradients3(const uchar* __restrict u0, const uchar* __restrict u1, const uchar* __restrict u2,
                          const uchar* __restrict c0, const uchar* __restrict c1, const uchar* __restrict c2,
                          const uchar* __restrict d0, const uchar* __restrict d1, const uchar* __restrict d2,
                          int width, short* __restrict dx, short* __restrict dy, int* __restrict m) {
  for (int x = 1; x < width - 1; ++x) {
    const int gx0 = int(c0[x + 1]) - int(c0[x - 1]), gy0 = int(d0[x]) - int(u0[x]);
    const int gx1 = int(c1[x + 1]) - int(c1[x - 1]), gy1 = int(d1[x]) - int(u1[x]);
    const int gx2 = int(c2[x + 1]) - int(c2[x - 1]), gy2 = int(d2[x]) - int(u2[x]);
    const int g0 = gx0 * gx0 + gy0 * gy0, g1 = gx1 * gx1 + gy1 * gy1, g2 = gx2 * gx2 + gy2 * gy2;
    const bool b1 = g1 > g0;
    int best = b1 ? g1 : g0, bx = b1 ? gx1 : gx0, by = b1 ? gy1 : gy0;
    const bool b2 = g2 > best;
    best = b2 ? g2 : best;
    bx = b2 ? gx2 : bx;
    by = b2 ? gy2 : by;
    dx[x] = short(bx);
    dy[x] = short(by);
    m[x] = best;
  }
}

inline void RowGradients1(const uchar* __restrict u, const uchar* __restrict c, const uchar* __restrict d, int width,
                          short* __restrict dx, short* __restrict dy, int* __restrict m) {
  for (int x = 1; x < width - 1; ++x) {
    const int gx = int(c[x + 1]) - int(c[x - 1]), gy = int(d[x]) - int(u[x]);
    dx[x] = short(gx);
    dy[x] = short(gy);
    m[x] = gx * gx + gy * gy;
  }
}

// Orientation bin (0..17, 255 = no gradient) and magnitude of every pixel of `image` (the
// colour channel with the largest gradient). Row 0, the last row and the outer columns get no
// gradient. The buffers are reused.
SLOWMARK_AVX2_CLONES void PixelGradients(const cv::Mat& image, std::vector<unsigned char>& bins, std::vector<float>& mags) {
  static const GradientTable kTable;
  const int channels = image.channels();
  const int height = image.rows, width = image.cols;
  bins.assign(size_t(height) * width, 255);
  mags.resize(size_t(height) * width);  // read only where bins != 255 (no fill)
  thread_local std::vector<cv::Mat> planes;
  if (channels == 3) {
    cv::split(image, planes);
  } else {
    planes.assign(1, image);
  }
  thread_local std::vector<short> dx, dy;
  thread_local std::vector<int> m;
  dx.resize(size_t(width));
  dy.resize(size_t(width));
  m.resize(size_t(width));
  for (int y = 1; y < height - 1; ++y) {
    if (channels == 3) {
      RowGradients3(planes[0].ptr<uchar>(y - 1), planes[1].ptr<uchar>(y - 1), planes[2].ptr<uchar>(y - 1),
                    planes[0].ptr<uchar>(y), planes[1].ptr<uchar>(y), planes[2].ptr<uchar>(y),
                    planes[0].ptr<uchar>(y + 1), planes[1].ptr<uchar>(y + 1), planes[2].ptr<uchar>(y + 1), width,
                    dx.data(), dy.data(), m.data());
    } else {
      RowGradients1(planes[0].ptr<uchar>(y - 1), planes[0].ptr<uchar>(y), planes[0].ptr<uchar>(y + 1), width,
                    dx.data(), dy.data(), m.data());
    }
    unsigned char* bin_row = bins.data() + size_t(y) * width;
    float* mag_row = mags.data() + size_t(y) * width;
    for (int x = 1; x < width - 1; ++x) mag_row[x] = std::sqrt(float(m[size_t(x)]));
    for (int x = 1; x < width - 1; ++x) {
      if (m[size_t(x)] <= 0) continue;
      bin_row[x] = kTable.bin[size_t(dy[size_t(x)] + 255) * GradientTable::kSide + size_t(dx[size_t(x)] + 255)];
    }
  }
}

// 18-bin histograms per cell (cell_h rows high, cell_w px wide, possibly fractional, the
// first cell starting at column x0 of the gradient image), with bilinear spatial
// interpolation. `hist` is reused between calls (no fresh pages per pyramid level). The
// interpolation's columns and weights depend on x only: they are tabulated once per call, with
// weight 0 (and an index inside the map) where a neighbour cell lies outside, so the pixel loop
// has no bounds tests. The products are the same as the direct form's ((vy · vx) · magnitude).
SLOWMARK_AVX2_CLONES void CellHistograms(const std::vector<unsigned char>& bins, const std::vector<float>& mags, int width, int height,
                    int cell_h, double cell_w, double x0, int rows, int cols, std::vector<float>& hist) {
  hist.assign(size_t(rows) * cols * 18, 0.f);
  const float inv_w = float(1.0 / cell_w);
  thread_local std::vector<int> left, right;  // bin offsets (cell · 18) of the two neighbour cells
  thread_local std::vector<float> w_left, w_right;
  left.resize(size_t(width));
  right.resize(size_t(width));
  w_left.resize(size_t(width));
  w_right.resize(size_t(width));
  for (int x = 0; x < width; ++x) {
    const float xp = float((x - x0 + 0.5) * inv_w) - 0.5f;
    const int ix = int(std::floor(xp));
    const float vx1 = xp - ix, vx0 = 1 - vx1;
    const bool in0 = ix >= 0 && ix < cols, in1 = ix + 1 >= 0 && ix + 1 < cols;
    left[size_t(x)] = (in0 ? ix : 0) * 18;
    right[size_t(x)] = (in1 ? ix + 1 : 0) * 18;
    w_left[size_t(x)] = in0 ? vx0 : 0.f;
    w_right[size_t(x)] = in1 ? vx1 : 0.f;
  }
  for (int y = 1; y < height - 1; ++y) {
    const unsigned char* bin_row = bins.data() + size_t(y) * width;
    const float* mag_row = mags.data() + size_t(y) * width;
    const float yp = (y + 0.5f) / cell_h - 0.5f;
    const int iy = int(std::floor(yp));
    const float vy1 = yp - iy, vy0 = 1 - vy1;
    const bool row0 = iy >= 0 && iy < rows, row1 = iy + 1 >= 0 && iy + 1 < rows;
    if (!row0 && !row1) continue;
    // A row outside the map gets weight 0 on a row inside it (adding +0 changes nothing).
    float* h0 = hist.data() + size_t(row0 ? iy : iy + 1) * cols * 18;
    float* h1 = hist.data() + size_t(row1 ? iy + 1 : iy) * cols * 18;
    const float wy0 = row0 ? vy0 : 0.f, wy1 = row1 ? vy1 : 0.f;
    for (int x = 1; x < width - 1; ++x) {
      const int bin = bin_row[x];
      if (bin == 255) continue;
      const float magnitude = mag_row[x];
      const float wl = w_left[size_t(x)], wr = w_right[size_t(x)];
      const int l = left[size_t(x)] + bin, r = right[size_t(x)] + bin;
      h0[l] += wy0 * wl * magnitude;
      h1[l] += wy1 * wl * magnitude;
      h0[r] += wy0 * wr * magnitude;
      h1[r] += wy1 * wr * magnitude;
    }
  }
}

// Inverse norms of the 2 × 2-cell blocks of the histograms (rows × cols cells): block (br, bc)
// covers cells (br − 1 .. br, bc − 1 .. bc), br in 0..rows, bc in 0..cols (clamped at the map's
// border); inv_norm has (rows + 1) × (cols + 1) entries.
SLOWMARK_AVX2_CLONES void BlockInverseNorms(const std::vector<float>& hist, int rows, int cols,
                                            std::vector<float>& inv_norm) {
  thread_local std::vector<float> energy;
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
  constexpr float kEps = 1e-4f;
  const int bcols = cols + 1;
  inv_norm.resize(size_t(rows + 1) * bcols);
  for (int br = 0; br <= rows; ++br)
    for (int bc = 0; bc < bcols; ++bc)
      inv_norm[size_t(br) * bcols + bc] =
          1.f / std::sqrt(E(br - 1, bc - 1) + E(br, bc - 1) + E(br - 1, bc) + E(br, bc) + kEps);
}

// The 31 features of one cell from its 18-bin histogram h and the inverse norms n[4] of the
// blocks around it, in the order (dr, dc) = (-1,-1), (-1,0), (0,-1), (0,0): the 18 sensitive
// and 9 insensitive values, each the mean of its 4 block-normalized values truncated at 0.2
// (f[0..26]), then the 4 texture values (f[27..30]). The 27 values are laid side by side,
// padded to 32 floats, so every loop is a few full vectors; the texture sums (over the 18
// sensitive values of a block) are a short tree, not a chain of 18 dependent adds.
inline void CellFeaturesPortable(const float* h, const float n[4], float* f) {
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

#ifdef SLOWMARK_HOG_AVX2
// CellFeaturesPortable in AVX2 registers, the same operations in the same order (bit-identical
// features), without the scalar stores into x[] that the compiler's version reloads as vectors
// (store-forwarding stalls: this function was a fifth of the detection time).
__attribute__((target("avx2,fma"))) inline void CellFeaturesAvx2(const float* h, const float n[4], float* f) {
  const __m256 lo = _mm256_loadu_ps(h), mid = _mm256_loadu_ps(h + 8);
  const __m256 s = _mm256_add_ps(lo, _mm256_loadu_ps(h + 9));  // s[o] = h[o] + h[o + 9], o < 8
  const float s8 = h[8] + h[17];
  const __m256 zero = _mm256_setzero_ps();
  // x2 = (h16, h17, s0 .. s5), x3 = (s6, s7, s8, 0 ...).
  const __m256 h16 = _mm256_permutevar8x32_ps(_mm256_loadu_ps(h + 10), _mm256_setr_epi32(6, 7, 0, 0, 0, 0, 0, 0));
  const __m256 x2 = _mm256_blend_ps(_mm256_permutevar8x32_ps(s, _mm256_setr_epi32(0, 0, 0, 1, 2, 3, 4, 5)), h16, 0x03);
  __m256 x3 = _mm256_permutevar8x32_ps(s, _mm256_setr_epi32(6, 7, 0, 0, 0, 0, 0, 0));
  x3 = _mm256_blend_ps(_mm256_blend_ps(x3, _mm256_set1_ps(s8), 0x04), zero, 0xF8);
  const __m256 cap = _mm256_set1_ps(0.2f);
  __m256 a0 = zero, a1 = zero, a2 = zero, a3 = zero;
  float texture[4];
  for (int b = 0; b < 4; ++b) {
    const __m256 nb = _mm256_set1_ps(n[b]);
    // min(x·n, 0.2) as std::min(x·n, 0.2f): 0.2 only when 0.2 < x·n.
    const __m256 v0 = _mm256_min_ps(_mm256_mul_ps(lo, nb), cap), v1 = _mm256_min_ps(_mm256_mul_ps(mid, nb), cap);
    const __m256 v2 = _mm256_min_ps(_mm256_mul_ps(x2, nb), cap), v3 = _mm256_min_ps(_mm256_mul_ps(x3, nb), cap);
    a0 = _mm256_add_ps(a0, v0);
    a1 = _mm256_add_ps(a1, v1);
    a2 = _mm256_add_ps(a2, v2);
    a3 = _mm256_add_ps(a3, v3);
    const __m256 t = _mm256_add_ps(v0, v1);
    const __m128 u = _mm_add_ps(_mm256_castps256_ps128(t), _mm256_extractf128_ps(t, 1));  // t[o] + t[o + 4]
    const __m128 pairs = _mm_hadd_ps(u, u);                                                // (u0 + u1, u2 + u3, ...)
    const __m128 w = _mm256_castps256_ps128(v2);                                          // v16, v17
    const float sum = (_mm_cvtss_f32(pairs) + _mm_cvtss_f32(_mm_shuffle_ps(pairs, pairs, 1))) +
                      (_mm_cvtss_f32(w) + _mm_cvtss_f32(_mm_shuffle_ps(w, w, 1)));
    texture[b] = 0.2357f * sum;
  }
  const __m256 half = _mm256_set1_ps(0.5f);
  _mm256_storeu_ps(f, _mm256_mul_ps(half, a0));
  _mm256_storeu_ps(f + 8, _mm256_mul_ps(half, a1));
  _mm256_storeu_ps(f + 16, _mm256_mul_ps(half, a2));
  const __m256 last = _mm256_blend_ps(_mm256_mul_ps(half, a3),
                                      _mm256_setr_ps(0, 0, 0, texture[0], texture[1], texture[2], texture[3], 0), 0x78);
  _mm256_maskstore_ps(f + 24, _mm256_setr_epi32(-1, -1, -1, -1, -1, -1, -1, 0), last);  // f[24..30] only
}

#endif

// The features of every cell of map row r (cells kPadCells .. out_cols + kPadCells of the
// histogram row), with CellFeatures.
template <void (*CellFeatures)(const float*, const float[4], float*)>
void NormalizeRow(const std::vector<float>& hist, const std::vector<float>& inv_norm, int r, int cols, int out_cols,
                  HogMap& map) {
  const int bcols = cols + 1;
  for (int c = 0; c < out_cols; ++c) {
    const int pc = c + kPadCells;
    const float n[4] = {inv_norm[size_t(r) * bcols + pc], inv_norm[size_t(r) * bcols + pc + 1],
                        inv_norm[size_t(r + 1) * bcols + pc], inv_norm[size_t(r + 1) * bcols + pc + 1]};
    CellFeatures(&hist[(size_t(r) * cols + pc) * 18], n, map.At(r, c));
  }
}

SLOWMARK_AVX2_CLONES void NormalizeRowPortable(const std::vector<float>& hist, const std::vector<float>& inv_norm,
                                               int r, int cols, int out_cols, HogMap& map) {
  NormalizeRow<CellFeaturesPortable>(hist, inv_norm, r, cols, out_cols, map);
}

#ifdef SLOWMARK_HOG_AVX2
__attribute__((target("avx2,fma"))) void NormalizeRowAvx2(const std::vector<float>& hist,
                                                          const std::vector<float>& inv_norm, int r, int cols,
                                                          int out_cols, HogMap& map) {
  NormalizeRow<CellFeaturesAvx2>(hist, inv_norm, r, cols, out_cols, map);
}
#endif

// Block normalization of the histograms (rows × (out_cols + 2 kPadCells) cells) into `map`.
// Each 2 × 2-cell block's inverse norm is computed once and shared by its four cells.
void Normalize(const std::vector<float>& hist, int rows, int out_cols, HogLayout layout, HogMap& map) {
  const int cols = out_cols + 2 * kPadCells;
  thread_local std::vector<float> inv_norm;
  BlockInverseNorms(hist, rows, cols, inv_norm);
  map.rows = rows;
  map.cols = out_cols;
  map.stride = layout.stride;
  map.ext_cols = out_cols + layout.extra_cols;
  map.data.resize(size_t(rows) * map.ext_cols * map.stride);
#ifdef SLOWMARK_HOG_AVX2
  if (HaveAvx2()) {
    for (int r = 0; r < rows; ++r) NormalizeRowAvx2(hist, inv_norm, r, cols, out_cols, map);
    return;
  }
#endif
  for (int r = 0; r < rows; ++r) NormalizeRowPortable(hist, inv_norm, r, cols, out_cols, map);
}

}  // namespace

void HogCellFeaturesPortable(const float* hist, const float inv_norms[4], float* out) {
  CellFeaturesPortable(hist, inv_norms, out);
}

void HogCellFeatures(const float* hist, const float inv_norms[4], float* out) {
#ifdef SLOWMARK_HOG_AVX2
  if (HaveAvx2()) return CellFeaturesAvx2(hist, inv_norms, out);
#endif
  CellFeaturesPortable(hist, inv_norms, out);
}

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
