#include "landmarks/window_scores.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace slowmark {
namespace {

// The definition, summed in double: out[c] = bias + Σ_dy Σ_j w[dy·L + j] · f[dy·stride + c·dims + j].
std::vector<double> Reference(const std::vector<float>& w, int cells_w, int cells_h, int dims, float bias,
                              const std::vector<float>& f, size_t stride, int cols) {
  std::vector<double> out(size_t(cols), bias);
  const int length = cells_w * dims;
  for (int c = 0; c < cols; ++c)
    for (int dy = 0; dy < cells_h; ++dy)
      for (int j = 0; j < length; ++j) out[size_t(c)] += double(w[size_t(dy * length + j)]) * f[dy * stride + size_t(c) * dims + j];
  return out;
}

struct Case {
  int cells_w, cells_h, dims, cols;
};

class WindowScoresTest : public ::testing::TestWithParam<Case> {};

TEST_P(WindowScoresTest, BothKernelsMatchTheDefinition) {
  const Case k = GetParam();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  const int map_cols = k.cols - 1 + k.cells_w + 3;  // a little more than the windows need
  const size_t stride = size_t(map_cols) * k.dims;
  // The map holds exactly cells_h rows: a kernel reading past its last window faults or (under
  // the sanitizers) reports it; values past the windows would change the sums.
  std::vector<float> f(stride * k.cells_h), w(size_t(k.cells_w) * k.cells_h * k.dims);
  for (float& x : f) x = u(rng);
  for (float& x : w) x = u(rng);
  const float bias = 0.25f;
  const std::vector<double> expected = Reference(w, k.cells_w, k.cells_h, k.dims, bias, f, stride, k.cols);
  std::vector<float> fast(size_t(k.cols), -99.f), portable(size_t(k.cols), -99.f);
  WindowScoresRow(w.data(), k.cells_w, k.cells_h, k.dims, bias, f.data(), stride, k.cols, fast.data());
  WindowScoresRowPortable(w.data(), k.cells_w, k.cells_h, k.dims, bias, f.data(), stride, k.cols, portable.data());
  const double tolerance = 1e-5 * k.cells_w * k.cells_h * k.dims;
  for (int c = 0; c < k.cols; ++c) {
    EXPECT_NEAR(fast[size_t(c)], expected[size_t(c)], tolerance) << "window " << c;
    EXPECT_NEAR(portable[size_t(c)], expected[size_t(c)], tolerance) << "window " << c;
  }
}

// Template rows whose length is a multiple of 8 floats and not; window counts with and without
// a tail of fewer than 4; the detector's 34 features per cell.
INSTANTIATE_TEST_SUITE_P(Shapes, WindowScoresTest,
                         ::testing::Values(Case{5, 6, 34, 37}, Case{6, 5, 34, 40}, Case{3, 3, 8, 9}, Case{2, 7, 31, 1},
                                           Case{4, 4, 34, 3}, Case{1, 1, 5, 6}));

TEST(WindowScores, OnlyTheWindowsCellsCount) {
  // A one-hot template picks one cell feature: the score is that feature of the window's cell.
  const int cells_w = 3, cells_h = 2, dims = 10, cols = 9, map_cols = cols + cells_w - 1;
  const size_t stride = size_t(map_cols) * dims;
  std::vector<float> f(stride * cells_h), w(size_t(cells_w) * cells_h * dims, 0.f);
  for (size_t i = 0; i < f.size(); ++i) f[i] = float(i);
  w[size_t(1 * cells_w * dims + 2 * dims + 7)] = 1.f;  // row 1, cell 2, feature 7
  std::vector<float> out(static_cast<size_t>(cols));
  WindowScoresRow(w.data(), cells_w, cells_h, dims, 0.f, f.data(), stride, cols, out.data());
  for (int c = 0; c < cols; ++c) EXPECT_FLOAT_EQ(out[size_t(c)], float(stride + size_t(c + 2) * dims + 7)) << c;
}

}  // namespace
}  // namespace slowmark
