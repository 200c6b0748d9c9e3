#include "localize/zones/zone_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/error.h"
#include "tests/zones/zone_test_util.h"

namespace slowmark::zones {
namespace {

TEST(ZoneFeatureOptions, DefaultsPassCheck) { EXPECT_NO_THROW(ZoneFeatureOptions{}.Check()); }

TEST(WindowSide, FortyPixelsAt240AndScaledOtherwise) {
  const ZoneFeatureOptions o;
  EXPECT_EQ(WindowSide(o, 240), 40);
  EXPECT_EQ(WindowSide(o, 120), 20);
  EXPECT_EQ(WindowSide(o, 480), 80);
  EXPECT_EQ(WindowSide(o, 160), 27);  // the paper's 208 x 160 images: round(40 * 160 / 240)
  EXPECT_EQ(WindowSide(o, 16), 8);    // never below min_window_px
}

TEST(ZoneFeatureExtractor, HistogramsSumToOneOnePerWindow) {
  ZoneFeatureOptions ungated;  // every window gives a hue feature (the gate: HueGateDropsGreyAndDarkPixels)
  ungated.hue_min_saturation = 0, ungated.hue_min_value = 0, ungated.hue_min_coloured = 0;
  ZoneFeatureExtractor extractor(ungated);
  ImageFeatures f;
  extractor.Extract(testing::ZoneImage(0, 3, 240, 80), &f);
  // 80 px high: 13 px windows, 18 x 6 of them.
  ASSERT_EQ(f.Count(Space::kHue), 18 * 6);
  ASSERT_EQ(f.Count(Space::kGrey), 18 * 6);
  for (const Space s : {Space::kHue, Space::kGrey})
    for (int i = 0; i < f.Count(s); ++i) {
      const float* h = f.Feature(s, i);
      EXPECT_NEAR(std::accumulate(h, h + kHistogramBins, 0.0), 1.0, 1e-4);
    }
  EXPECT_GT(f.Count(Space::kSift), 5);
  for (int i = 0; i < f.Count(Space::kSift); ++i) {
    const float* d = f.Feature(Space::kSift, i);
    double norm = 0;
    for (int k = 0; k < kSiftDims; ++k) norm += d[k] * d[k];
    EXPECT_NEAR(norm, 1.0, 1e-4);  // unit length
  }
}

TEST(ZoneFeatureExtractor, HueAndNormalizedGreyBins) {
  ZoneFeatureOptions ungated;  // the grey ramp keeps its hue windows too
  ungated.hue_min_saturation = 0, ungated.hue_min_value = 0, ungated.hue_min_coloured = 0;
  ZoneFeatureExtractor extractor(ungated);
  ImageFeatures f;
  // Pure green (H = 60 of 0..179 -> bin 60 * 16 / 180 = 5) left, a grey ramp right.
  cv::Mat image(40, 80, CV_8UC3, cv::Scalar(0, 255, 0));
  for (int y = 0; y < 40; ++y)
    for (int x = 40; x < 80; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b::all(uchar(100 + (x - 40)));
  extractor.Extract(image, &f);
  ASSERT_EQ(f.Count(Space::kHue), 10 * 5);  // 40 px high: 8 px windows (the minimum), 10 x 5
  EXPECT_FLOAT_EQ(f.Feature(Space::kHue, 0)[5], 1.f);
  // A flat window: everything in grey bin 0.
  EXPECT_FLOAT_EQ(f.Feature(Space::kGrey, 0)[0], 1.f);
  // A ramp window (x 40..47, grey 100..107) is stretched to [0, 1]: its 8 levels spread over the bins.
  const float* ramp = f.Feature(Space::kGrey, 5);
  int used = 0;
  for (int b = 0; b < kHistogramBins; ++b) used += ramp[b] > 0;
  EXPECT_EQ(used, 8);
}

// The hue gate: grey and dark pixels carry no hue, and a window with too few coloured pixels
// gives no hue feature; the histogram is over the coloured pixels only.
TEST(ZoneFeatureExtractor, HueGateDropsGreyAndDarkPixels) {
  // 240 px high: 40 px windows, 3 x 6. Column 0 green; column 1 grey (rows 0..119) and dark
  // green (V = 20, rows 120..239); column 2 green with its left 10 px grey (75 % coloured).
  cv::Mat image(240, 120, CV_8UC3, cv::Scalar(0, 200, 0));
  image(cv::Rect(40, 0, 40, 120)).setTo(cv::Scalar(128, 128, 128));
  image(cv::Rect(40, 120, 40, 120)).setTo(cv::Scalar(0, 20, 0));
  image(cv::Rect(80, 0, 10, 240)).setTo(cv::Scalar(128, 128, 128));
  ImageFeatures f;
  ZoneFeatureOptions all;
  all.hue_min_saturation = 0, all.hue_min_value = 0, all.hue_min_coloured = 0;
  ZoneFeatureExtractor(all).Extract(image, &f);
  ASSERT_EQ(f.Count(Space::kHue), 18);  // every window
  ZoneFeatureOptions gated;
  gated.hue_min_saturation = 40, gated.hue_min_value = 30, gated.hue_min_coloured = 0.5;
  ZoneFeatureExtractor(gated).Extract(image, &f);
  ASSERT_EQ(f.Count(Space::kHue), 12);  // columns 0 and 2; none from the grey and the dark windows
  for (int i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(f.Feature(Space::kHue, i)[5], 1.f) << i;  // green only
  EXPECT_EQ(f.Count(Space::kGrey), 18);  // the grey space keeps every window
  gated.hue_min_coloured = 0.8;          // column 2 is 75 % coloured: now too few
  ZoneFeatureExtractor(gated).Extract(image, &f);
  EXPECT_EQ(f.Count(Space::kHue), 6);
}

TEST(ZoneFeatureExtractor, RefusesBadImages) {
  ZoneFeatureExtractor extractor({});
  ImageFeatures f;
  EXPECT_THROW(extractor.Extract(cv::Mat(), &f, "x.png"), Error);
  EXPECT_THROW(extractor.Extract(cv::Mat(40, 40, CV_8UC1, cv::Scalar(0)), &f, "x.png"), Error);
  try {
    extractor.Extract(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), &f, "x.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.png: image 4 x 4 px is smaller than one histogram window"), std::string::npos);
  }
}

}  // namespace
}  // namespace slowmark::zones
