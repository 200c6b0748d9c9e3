// Sliding-window scores of a linear template over a feature map (the landmark detector's scan,
// landmarks/detector.h): for one row of windows,
//   out[c] = bias + Σ_{dy < cells_h} Σ_{j < cells_w·dims} w[dy·cells_w·dims + j] · f[dy·row_stride + c·dims + j]
// for c < cols, where f points at the window row's first cell and a map row holds its cells'
// `dims` features contiguously (row_stride floats apart). Every window's cells must lie in the
// map: cols − 1 + cells_w cells per map row at least (a panorama's map is extended by wrapped
// columns for this).
//
// Why not one matrix product per level (the detector's first version: P = W·F, then the
// shifted rows of P summed): the product writes taps × cells floats and reads them back, and
// packs its operands; this direct form reads the map in place. On a CPU with AVX2 and FMA a
// hand-vectorized kernel is used (chosen at run time, the build stays portable); otherwise a
// plain loop. Both sum in float; they differ only in rounding.
#pragma once

#include <cstddef>

namespace slowmark {

void WindowScoresRow(const float* w, int cells_w, int cells_h, int dims, float bias, const float* f,
                     std::size_t row_stride, int cols, float* out);

// The portable loop alone (tests compare the two).
void WindowScoresRowPortable(const float* w, int cells_w, int cells_h, int dims, float bias, const float* f,
                             std::size_t row_stride, int cols, float* out);

}  // namespace slowmark
