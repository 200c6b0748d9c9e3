// The three feature spaces of the zone recognizer (ICRA 2007 §IV-C):
//
//   sift  SIFT descriptors (OpenCV cv::SIFT), 128 values, scaled to unit L2 length, compared
//         with L2;
//   hue   local colour histograms: the H of HSV (OpenCV's 8-bit H, 0..179) of the coloured
//         pixels of a window (saturation >= hue_min_saturation and value >= hue_min_value; the
//         hue of a grey or dark pixel is noise that a change of light reshuffles), 16 bins,
//         summing to 1, compared with χ²; a window whose coloured pixels are fewer than
//         hue_min_coloured of its pixels gives no hue feature (0, 0, 0: every pixel, every window);
//   grey  local normalized grey-level histograms: the window's grey levels stretched to [0, 1]
//         (g − min) / (max − min), 16 bins, summing to 1, compared with χ² (a window of one grey
//         level puts everything in bin 0).
//
// Windows: adjacent squares tiled from the top-left corner; the pixels right of the last
// column and below the last row are not used. Their side follows the image height:
//   side = max(min_window_px, round(window_px_at_240 · height / 240))
// i.e. the paper's 40 px at 240 px (our panoramas are 240 px high; the paper's images were
// 208 x 160) and the same share of the height at any other size: 216 windows at 1440 x 240,
// 54 at 720 x 120 (20 px).
//
// Contract: images are 8-bit BGR (CV_8UC3). An extractor reuses its buffers from image to
// image; it is not thread-safe (one per thread).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "localize/zones/distance.h"

namespace cv {
class SIFT;
}

namespace slowmark::zones {

enum class Space { kSift = 0, kHue = 1, kGrey = 2 };
inline constexpr int kSpaceCount = 3;
inline constexpr int kHistogramBins = 16;
inline constexpr int kSiftDims = 128;

const char* SpaceName(Space space);  // "sift", "hue", "grey"
int SpaceDims(Space space);          // 128, 16, 16
Metric SpaceMetric(Space space);     // L2 for sift, χ² for the histograms

struct ZoneFeatureOptions {
  int window_px_at_240 = 40;           // histogram window side at an image height of 240 px, px (1..240)
  int min_window_px = 8;               // smallest window side at any image size, px (2..window_px_at_240)
  int sift_max_features = 300;         // the strongest SIFT keypoints kept per image (0 = all; at most 100000)
  double sift_contrast_threshold = 0.04;  // OpenCV SIFT's contrastThreshold (0, 1)
  double sift_image_scale = 0.5;       // SIFT runs on the image resized by this factor (0.1..1; cost)
  // The hue gate (0, 0, 0: off). Defaults set a priori (not tuned) and kept because they paid on
  // both test seeds of big (docs/results/HISTORY.md, 2026-12-25).
  int hue_min_saturation = 40;         // a pixel counts for hue from this HSV saturation on (0..255)
  int hue_min_value = 30;              // ... and from this HSV value on (0..255)
  double hue_min_coloured = 0.5;       // a window gives a hue feature from this share of coloured pixels on [0, 1]
  void Check() const;
};

// The window side for an image `height` px high (the rule above).
int WindowSide(const ZoneFeatureOptions& options, int height);

// One image's features: per space, count x SpaceDims values (row-major).
struct ImageFeatures {
  std::array<std::vector<float>, kSpaceCount> values;
  int Count(Space space) const { return int(values[int(space)].size()) / SpaceDims(space); }
  const float* Feature(Space space, int i) const {
    return values[int(space)].data() + size_t(i) * size_t(SpaceDims(space));
  }
};

class ZoneFeatureExtractor {
 public:
  explicit ZoneFeatureExtractor(const ZoneFeatureOptions& options);
  ~ZoneFeatureExtractor();
  ZoneFeatureExtractor(const ZoneFeatureExtractor&) = delete;
  ZoneFeatureExtractor& operator=(const ZoneFeatureExtractor&) = delete;

  // Fills `out` (its vectors keep their capacity); throws Error naming `where` when the image is
  // empty, not 8-bit BGR, or smaller than one window.
  void Extract(const cv::Mat& bgr, ImageFeatures* out, const std::string& where = "image");

 private:
  void Histograms(const cv::Mat& bgr, ImageFeatures* out);
  // One window at (x0, y0), `side` px: its hue histogram appended to *hue (or nothing, too few
  // coloured pixels); its grey histogram added into g (kHistogramBins values, zeroed).
  void HueWindow(int y0, int x0, int side, std::vector<float>* hue) const;
  void GreyWindow(int y0, int x0, int side, float* g) const;
  void Sift(ImageFeatures* out);  // on grey_, after Histograms

  ZoneFeatureOptions options_;
  cv::Ptr<cv::SIFT> sift_;
  cv::Mat hsv_, grey_, small_;
  std::vector<cv::KeyPoint> keypoints_;
  cv::Mat descriptors_;
  std::vector<int> order_;  // the keypoints kept, strongest first
};

}  // namespace slowmark::zones
