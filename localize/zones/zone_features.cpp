#include "localize/zones/zone_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::zones {

const char* SpaceName(Space space) {
  switch (space) {
    case Space::kSift: return "sift";
    case Space::kHue: return "hue";
    case Space::kGrey: return "grey";
  }
  return "?";
}

int SpaceDims(Space space) { return space == Space::kSift ? kSiftDims : kHistogramBins; }

Metric SpaceMetric(Space space) { return space == Space::kSift ? Metric::kL2 : Metric::kChiSquare; }

void ZoneFeatureOptions::Check() const {
  const char* o = "ZoneFeatureOptions";
  CheckOption(window_px_at_240 >= 1 && window_px_at_240 <= 240, o, "window_px_at_240", "must be in 1..240",
              window_px_at_240);
  CheckOption(min_window_px >= 2 && min_window_px <= std::max(2, window_px_at_240), o, "min_window_px",
              "must be in 2..window_px_at_240", min_window_px);
  CheckOption(sift_max_features >= 0 && sift_max_features <= 100000, o, "sift_max_features",
              "must be in 0..100000", sift_max_features);
  CheckOption(sift_contrast_threshold > 0 && sift_contrast_threshold < 1, o, "sift_contrast_threshold",
              "must be in (0, 1)", sift_contrast_threshold);
  CheckOption(sift_image_scale >= 0.1 && sift_image_scale <= 1, o, "sift_image_scale", "must be in [0.1, 1]",
              sift_image_scale);
  CheckOption(hue_min_saturation >= 0 && hue_min_saturation <= 255, o, "hue_min_saturation", "must be in 0..255",
              hue_min_saturation);
  CheckOption(hue_min_value >= 0 && hue_min_value <= 255, o, "hue_min_value", "must be in 0..255", hue_min_value);
  CheckOption(hue_min_coloured >= 0 && hue_min_coloured <= 1, o, "hue_min_coloured", "must be in [0, 1]",
              hue_min_coloured);
}

int WindowSide(const ZoneFeatureOptions& options, int height) {
  const int side = int(std::lround(options.window_px_at_240 * double(height) / 240.0));
  return std::max(options.min_window_px, side);
}

ZoneFeatureExtractor::ZoneFeatureExtractor(const ZoneFeatureOptions& options) : options_(options) {
  options_.Check();
  sift_ = cv::SIFT::create(0, 3, options_.sift_contrast_threshold, 10, 1.6, CV_32F);
}

ZoneFeatureExtractor::~ZoneFeatureExtractor() = default;

void ZoneFeatureExtractor::Extract(const cv::Mat& bgr, ImageFeatures* out, const std::string& where) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error(where + ": the zone features need an 8-bit BGR image");
  const int side = WindowSide(options_, bgr.rows);
  if (bgr.rows < side || bgr.cols < side)
    throw Error(where + ": image " + std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) +
                " px is smaller than one histogram window (" + std::to_string(side) + " px)");
  Histograms(bgr, out);
  Sift(out);
}

void ZoneFeatureExtractor::Histograms(const cv::Mat& bgr, ImageFeatures* out) {
  cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
  cv::cvtColor(bgr, grey_, cv::COLOR_BGR2GRAY);
  const int side = WindowSide(options_, bgr.rows);
  const int cols = bgr.cols / side, rows = bgr.rows / side;
  std::vector<float>& hue = out->values[int(Space::kHue)];
  std::vector<float>& grey = out->values[int(Space::kGrey)];
  hue.clear();
  grey.assign(size_t(cols) * size_t(rows) * kHistogramBins, 0.f);
  for (int wr = 0; wr < rows; ++wr)
    for (int wc = 0; wc < cols; ++wc) {
      HueWindow(wr * side, wc * side, side, &hue);
      GreyWindow(wr * side, wc * side, side, grey.data() + size_t(wr * cols + wc) * kHistogramBins);
    }
}

void ZoneFeatureExtractor::HueWindow(int y0, int x0, int side, std::vector<float>* hue) const {
  std::array<int, kHistogramBins> counts{};
  int coloured = 0;
  for (int y = y0; y < y0 + side; ++y) {
    const cv::Vec3b* p = hsv_.ptr<cv::Vec3b>(y) + x0;
    for (int x = 0; x < side; ++x) {
      if (p[x][1] < options_.hue_min_saturation || p[x][2] < options_.hue_min_value) continue;
      ++counts[size_t(p[x][0] * kHistogramBins / 180)];  // OpenCV's 8-bit H is 0..179
      ++coloured;
    }
  }
  if (coloured == 0 || coloured < options_.hue_min_coloured * double(side * side)) return;
  for (const int c : counts) hue->push_back(float(c) / float(coloured));
}

void ZoneFeatureExtractor::GreyWindow(int y0, int x0, int side, float* g) const {
  int lo = 255, hi = 0;
  for (int y = y0; y < y0 + side; ++y) {
    const uchar* p = grey_.ptr<uchar>(y) + x0;
    for (int x = 0; x < side; ++x) {
      lo = std::min(lo, int(p[x]));
      hi = std::max(hi, int(p[x]));
    }
  }
  const int range = hi - lo;
  const float weight = 1.f / float(side * side);
  for (int y = y0; y < y0 + side; ++y) {
    const uchar* p = grey_.ptr<uchar>(y) + x0;
    for (int x = 0; x < side; ++x)
      g[range > 0 ? std::min(kHistogramBins - 1, (int(p[x]) - lo) * kHistogramBins / range) : 0] += weight;
  }
}

void ZoneFeatureExtractor::Sift(ImageFeatures* out) {
  const cv::Mat* input = &grey_;
  if (options_.sift_image_scale < 1) {
    cv::resize(grey_, small_, cv::Size(), options_.sift_image_scale, options_.sift_image_scale, cv::INTER_AREA);
    input = &small_;
  }
  keypoints_.clear();
  sift_->detectAndCompute(*input, cv::noArray(), keypoints_, descriptors_);
  // OpenCV's SIFT finds its keypoints in parallel, so their order (and which of equally strong
  // ones its own nfeatures limit keeps) varies from run to run; the strongest are chosen here
  // in a fixed order instead: response, then position, size and angle.
  order_.resize(keypoints_.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = int(i);
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    const cv::KeyPoint &p = keypoints_[size_t(a)], &q = keypoints_[size_t(b)];
    if (p.response != q.response) return p.response > q.response;
    if (p.pt.y != q.pt.y) return p.pt.y < q.pt.y;
    if (p.pt.x != q.pt.x) return p.pt.x < q.pt.x;
    if (p.size != q.size) return p.size < q.size;
    return p.angle < q.angle;
  });
  if (options_.sift_max_features > 0 && int(order_.size()) > options_.sift_max_features)
    order_.resize(size_t(options_.sift_max_features));
  std::vector<float>& sift = out->values[int(Space::kSift)];
  sift.resize(order_.size() * kSiftDims);
  for (size_t r = 0; r < order_.size(); ++r) {
    const float* d = descriptors_.ptr<float>(order_[r]);
    double norm = 0;
    for (int k = 0; k < kSiftDims; ++k) norm += double(d[k]) * d[k];
    const float scale = norm > 0 ? float(1 / std::sqrt(norm)) : 0.f;
    float* o = sift.data() + r * kSiftDims;
    for (int k = 0; k < kSiftDims; ++k) o[k] = d[k] * scale;
  }
}

}  // namespace slowmark::zones
