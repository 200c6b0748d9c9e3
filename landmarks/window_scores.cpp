#include "landmarks/window_scores.h"

#include "core/cpu_dispatch.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SLOWMARK_WINDOW_SCORES_AVX2 1
#endif

namespace slowmark {
namespace {

#ifdef SLOWMARK_WINDOW_SCORES_AVX2
__attribute__((target("avx2,fma"))) inline float HorizontalSum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// Eight (then four) windows at a time share each load of the template: with four, the loads
// (five per four multiply-adds) were the limit. The last (length % 8) floats of a template row
// go through masked loads, so nothing past a window's cells is read.
__attribute__((target("avx2,fma"))) void WindowScoresRowAvx2(const float* w, int cells_w, int cells_h, int dims,
                                                             float bias, const float* f, std::size_t row_stride,
                                                             int cols, float* out) {
  const int length = cells_w * dims, full = length & ~7, rest = length - full;
  alignas(32) static const int kMaskTable[16] = {-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0};
  const __m256i mask = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kMaskTable + 8 - rest));
  int c = 0;
  for (; c + 8 <= cols; c += 8) {
    __m256 a[8];
    for (int k = 0; k < 8; ++k) a[k] = _mm256_setzero_ps();
    for (int dy = 0; dy < cells_h; ++dy) {
      const float* wr = w + std::size_t(dy) * length;
      const float* f0 = f + dy * row_stride + std::size_t(c) * dims;
      for (int j = 0; j < full; j += 8) {
        const __m256 wv = _mm256_loadu_ps(wr + j);
        for (int k = 0; k < 8; ++k) a[k] = _mm256_fmadd_ps(wv, _mm256_loadu_ps(f0 + k * dims + j), a[k]);
      }
      if (rest) {
        const __m256 wv = _mm256_maskload_ps(wr + full, mask);
        for (int k = 0; k < 8; ++k)
          a[k] = _mm256_fmadd_ps(wv, _mm256_maskload_ps(f0 + k * dims + full, mask), a[k]);
      }
    }
    for (int k = 0; k < 8; ++k) out[c + k] = bias + HorizontalSum(a[k]);
  }
  for (; c + 4 <= cols; c += 4) {
    __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
    for (int dy = 0; dy < cells_h; ++dy) {
      const float* wr = w + std::size_t(dy) * length;
      const float* f0 = f + dy * row_stride + std::size_t(c) * dims;
      const float *f1 = f0 + dims, *f2 = f1 + dims, *f3 = f2 + dims;
      for (int j = 0; j < full; j += 8) {
        const __m256 wv = _mm256_loadu_ps(wr + j);
        a0 = _mm256_fmadd_ps(wv, _mm256_loadu_ps(f0 + j), a0);
        a1 = _mm256_fmadd_ps(wv, _mm256_loadu_ps(f1 + j), a1);
        a2 = _mm256_fmadd_ps(wv, _mm256_loadu_ps(f2 + j), a2);
        a3 = _mm256_fmadd_ps(wv, _mm256_loadu_ps(f3 + j), a3);
      }
      if (rest) {
        const __m256 wv = _mm256_maskload_ps(wr + full, mask);
        a0 = _mm256_fmadd_ps(wv, _mm256_maskload_ps(f0 + full, mask), a0);
        a1 = _mm256_fmadd_ps(wv, _mm256_maskload_ps(f1 + full, mask), a1);
        a2 = _mm256_fmadd_ps(wv, _mm256_maskload_ps(f2 + full, mask), a2);
        a3 = _mm256_fmadd_ps(wv, _mm256_maskload_ps(f3 + full, mask), a3);
      }
    }
    out[c] = bias + HorizontalSum(a0);
    out[c + 1] = bias + HorizontalSum(a1);
    out[c + 2] = bias + HorizontalSum(a2);
    out[c + 3] = bias + HorizontalSum(a3);
  }
  for (; c < cols; ++c) {
    __m256 a = _mm256_setzero_ps();
    for (int dy = 0; dy < cells_h; ++dy) {
      const float* wr = w + std::size_t(dy) * length;
      const float* fr = f + dy * row_stride + std::size_t(c) * dims;
      for (int j = 0; j < full; j += 8) a = _mm256_fmadd_ps(_mm256_loadu_ps(wr + j), _mm256_loadu_ps(fr + j), a);
      if (rest) a = _mm256_fmadd_ps(_mm256_maskload_ps(wr + full, mask), _mm256_maskload_ps(fr + full, mask), a);
    }
    out[c] = bias + HorizontalSum(a);
  }
}

#endif

}  // namespace

void WindowScoresRowPortable(const float* w, int cells_w, int cells_h, int dims, float bias, const float* f,
                             std::size_t row_stride, int cols, float* out) {
  const int length = cells_w * dims;
  for (int c = 0; c < cols; ++c) {
    float sum = 0;
    for (int dy = 0; dy < cells_h; ++dy) {
      const float* wr = w + std::size_t(dy) * length;
      const float* fr = f + dy * row_stride + std::size_t(c) * dims;
      for (int j = 0; j < length; ++j) sum += wr[j] * fr[j];
    }
    out[c] = bias + sum;
  }
}

void WindowScoresRow(const float* w, int cells_w, int cells_h, int dims, float bias, const float* f,
                     std::size_t row_stride, int cols, float* out) {
#ifdef SLOWMARK_WINDOW_SCORES_AVX2
  if (HaveAvx2()) return WindowScoresRowAvx2(w, cells_w, cells_h, dims, bias, f, row_stride, cols, out);
#endif
  WindowScoresRowPortable(w, cells_w, cells_h, dims, bias, f, row_stride, cols, out);
}

}  // namespace slowmark
