// HOG feature maps (landmarks/hog.h): orientation channels, contrast invariance, the panorama's
// cyclic columns, stretched maps and windows.
#include "landmarks/hog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace slowmark {
namespace {

// An image dark left of column `edge` and bright right of it (or the reverse).
cv::Mat VerticalEdge(int rows, int cols, int edge, int dark, int bright, bool dark_left) {
  cv::Mat image(rows, cols, CV_8UC1, cv::Scalar(dark_left ? dark : bright));
  image.colRange(edge, cols).setTo(dark_left ? bright : dark);
  return image;
}

int ArgMax(const float* f, int begin, int end) { return int(std::max_element(f + begin, f + end) - f); }

TEST(Hog, PanoramaMapRollsWithTheImage) {
  cv::Mat image(48, 96, CV_8UC3);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  cv::Mat rolled;
  cv::hconcat(image.colRange(88, 96), image.colRange(0, 88), rolled);  // by 8 px = 2 cells
  const HogMap a = ComputeHog(image, 4, true), b = ComputeHog(rolled, 4, true);
  ASSERT_EQ(a.cols, 24);
  double max_diff = 0;
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c)
      for (int d = 0; d < kHogDims; ++d) max_diff = std::max(max_diff, double(std::abs(a.At(r, c)[d] - b.At(r, (c + 2) % 24)[d])));
  EXPECT_LT(max_diff, 1e-5);
  // A flat image has no gradient energy.
  const HogMap flat = ComputeHog(cv::Mat(16, 16, CV_8UC1, cv::Scalar(90)), 4, false);
  for (float v : flat.data) EXPECT_EQ(v, 0.f);
}

TEST(Hog, CellFeatureKernelsAgreeBitForBit) {
  // Histograms with zeros, small and large values and norms that do and do not truncate at 0.2.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 40);
  std::uniform_real_distribution<float> norm(0.001f, 0.2f);
  for (int k = 0; k < 500; ++k) {
    float hist[18], n[4];
    for (float& h : hist) h = (rng() % 4 == 0) ? 0.f : u(rng);
    for (float& v : n) v = norm(rng);
    // The output is followed by a guard: the kernels write exactly 31 floats.
    float fast[32], portable[32];
    fast[31] = portable[31] = -7.f;
    HogCellFeatures(hist, n, fast);
    HogCellFeaturesPortable(hist, n, portable);
    for (int d = 0; d < kHogDims; ++d) ASSERT_EQ(fast[d], portable[d]) << "case " << k << " feature " << d;
    EXPECT_EQ(fast[31], -7.f);
    // Features 0..26 are means of 4 values truncated at 0.2.
    for (int d = 0; d < 27; ++d) EXPECT_LE(fast[d], 0.2f * 2 + 1e-6f);
  }
}

TEST(Hog, AVerticalEdgeFillsTheHorizontalGradientsChannels) {
  // Columns 14..17 are one cell at 4 px; the edge at column 16 lies inside it. Dark to bright
  // along +x is orientation 0 of the contrast-sensitive channels; bright to dark is 9 (180
  // degrees). Both are orientation 0 of the contrast-insensitive ones (18..26).
  for (bool dark_left : {true, false}) {
    SCOPED_TRACE(dark_left ? "dark left" : "bright left");
    const HogMap map = ComputeHog(VerticalEdge(32, 32, 16, 40, 200, dark_left), 4, false);
    const float* f = map.At(4, 4);
    EXPECT_EQ(ArgMax(f, 0, 18), dark_left ? 0 : 9);
    EXPECT_EQ(ArgMax(f, 18, 27), 18);
    EXPECT_GT(f[dark_left ? 0 : 9], 0.1f);
    // A cell two cells away from the edge sees no gradient at all.
    const float* far = map.At(4, 1);
    for (int d = 0; d < kHogDims; ++d) EXPECT_EQ(far[d], 0.f) << d;
  }
}

TEST(Hog, FeaturesIgnoreTheEdgesContrast) {
  // The block normalization divides by the local gradient energy: a weak and a strong edge of
  // the same shape give nearly the same features (not exactly: the truncation at 0.2 and the
  // rounding of 8-bit gradients to orientation bins).
  const HogMap weak = ComputeHog(VerticalEdge(32, 32, 16, 100, 130, true), 4, false);
  const HogMap strong = ComputeHog(VerticalEdge(32, 32, 16, 20, 240, true), 4, false);
  ASSERT_EQ(weak.data.size(), strong.data.size());
  double max_diff = 0, max_value = 0;
  for (size_t i = 0; i < weak.data.size(); ++i) {
    max_diff = std::max(max_diff, double(std::abs(weak.data[i] - strong.data[i])));
    max_value = std::max(max_value, double(strong.data[i]));
  }
  EXPECT_GT(max_value, 0.1);
  EXPECT_LT(max_diff, 0.02);
}

TEST(Hog, WindowsWrapOnlyOnAPanorama) {
  cv::Mat image(32, 64, CV_8UC1);
  cv::randu(image, 0, 255);
  const HogMap map = ComputeHog(image, 4, true);
  ASSERT_EQ(map.cols, 16);
  // Columns 15, 0 and 1: across the seam, in the map's cyclic order.
  const std::vector<float> w = HogWindow(map, 2, 15, 2, 3, true);
  ASSERT_EQ(w.size(), size_t(2 * 3 * kHogDims));
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < kHogDims; ++d)
        ASSERT_EQ(w[size_t((r * 3 + c) * kHogDims + d)], map.At(2 + r, (15 + c) % 16)[d]);
  EXPECT_THROW(HogWindow(map, 2, 15, 2, 3, false), std::exception);
  EXPECT_THROW(HogWindow(map, 7, 0, 2, 3, true), std::exception);  // rows 7..8 of 8
}

TEST(Hog, StretchedMapsAndTheLayoutsExtension) {
  // A map of twice as many (half-width) cells sees the image as twice as wide: a window of 2
  // of its cells covers what 1 cell of the plain map covers.
  cv::Mat image(32, 64, CV_8UC3);
  cv::randu(image, 0, 255);
  std::vector<HogMap> maps;
  HogLayout layout;
  layout.stride = kHogDims + 3;
  layout.extra_cols = 4;
  ComputeHogMaps(image, 4, true, {16, 32}, &maps, layout);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0].cols, 16);
  EXPECT_EQ(maps[1].cols, 32);
  EXPECT_EQ(maps[1].rows, maps[0].rows);
  EXPECT_EQ(maps[0].stride, kHogDims + 3);
  EXPECT_EQ(maps[0].ext_cols, 16 + 4);
  // The first map's HOG values are those of ComputeHog; the extension repeats cells 0..3.
  const HogMap plain = ComputeHog(image, 4, true);
  FillExtension(&maps[0]);
  for (int r = 0; r < plain.rows; ++r) {
    for (int c = 0; c < plain.cols; ++c)
      for (int d = 0; d < kHogDims; ++d) ASSERT_FLOAT_EQ(maps[0].At(r, c)[d], plain.At(r, c)[d]) << r << "," << c;
    for (int c = 16; c < 20; ++c)
      for (int d = 0; d < maps[0].stride; ++d) ASSERT_EQ(maps[0].At(r, c)[d], maps[0].At(r, c - 16)[d]);
  }
}

}  // namespace
}  // namespace slowmark
