// The detector's pyramid levels (landmarks/feature_pyramid.h): the colour values per cell, and
// PyramidOptions::relative_brightness, whose brightness does not follow the level of the light.
#include "landmarks/feature_pyramid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace slowmark::detector {
namespace {

// A textured colour image, and the same under light of `gain` times the level.
cv::Mat Texture() {
  cv::Mat image(64, 256, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(20), cv::Scalar(140, 170, 200));
  cv::GaussianBlur(image, image, cv::Size(7, 7), 2);
  return image;
}

Level LevelOf(const cv::Mat& image, bool relative) {
  DetectorOptions o;
  o.pyramid.relative_brightness = relative;
  Level level;
  MakeLevels(image, 1.0, {1.0}, o, /*wrap=*/true, /*max_tw=*/4, &level);
  return level;
}

// The largest difference of colour value k (0, 1: chromaticity; 2: brightness) between two levels.
double MaxColourDifference(const Level& a, const Level& b, int k) {
  double worst = 0;
  for (int r = 0; r < a.rows(); ++r)
    for (int c = 0; c < a.cols(); ++c)
      worst = std::max(worst, double(std::abs(a.At(r, c)[kHogDims + k] - b.At(r, c)[kHogDims + k])));
  return worst;
}

TEST(FeaturePyramid, RelativeBrightnessDoesNotFollowTheLevelOfTheLight) {
  const cv::Mat bright = Texture();
  cv::Mat dim;
  bright.convertTo(dim, -1, 0.6);
  for (bool relative : {false, true}) {
    SCOPED_TRACE(relative ? "relative" : "absolute");
    const Level a = LevelOf(bright, relative), b = LevelOf(dim, relative);
    ASSERT_EQ(a.rows(), b.rows());
    ASSERT_EQ(a.cols(), b.cols());
    // Chromaticity is a ratio either way (up to the +3 in S and 8-bit rounding).
    EXPECT_LT(MaxColourDifference(a, b, 0), 0.03);
    EXPECT_LT(MaxColourDifference(a, b, 1), 0.03);
    if (relative)
      EXPECT_LT(MaxColourDifference(a, b, 2), 0.01);  // S / (S + the row's local mean S)
    else
      EXPECT_GT(MaxColourDifference(a, b, 2), 0.1);  // S / 768 falls with the light
  }
}

TEST(FeaturePyramid, RelativeBrightnessIsAHalfOnAFlatRowAndWrapsAroundAPanorama) {
  cv::Mat flat(16, 128, CV_8UC3, cv::Scalar(90, 100, 110));
  flat.colRange(124, 128).setTo(cv::Scalar(200, 210, 220));  // the last column of 4-px cells, bright
  const Level level = LevelOf(flat, true);
  ASSERT_EQ(level.cols(), 32);
  const int row = level.rows() / 2;
  EXPECT_NEAR(level.At(row, 16)[kHogDims + 2], 0.5, 1e-3);  // far from the bright cells
  // S = B + G + R + 3 of a flat and of a bright cell; the neighbourhood is ±4 cells (4 cell heights).
  const double flat_s = 303, bright_s = 633, mean_s = (8 * flat_s + bright_s) / 9;
  EXPECT_NEAR(level.At(row, 31)[kHogDims + 2], bright_s / (bright_s + mean_s), 1e-3);  // the bright cell
  // The first cell's neighbourhood reaches the bright cell across the seam (0.5 if it did not).
  EXPECT_NEAR(level.At(row, 0)[kHogDims + 2], flat_s / (flat_s + mean_s), 1e-3);
}

}  // namespace
}  // namespace slowmark::detector
