#include "localize/binary/optical_flow_motion.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {
namespace {

cv::Mat SmallGrey(const cv::Mat& frame, const OpticalFlowMotionOptions& o) {
  SLOWMARK_CHECK(!frame.empty() && frame.depth() == CV_8U) << "motion bit needs 8-bit frames";
  cv::Mat grey, small;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else grey = frame;
  cv::resize(grey, small, cv::Size(o.width, o.height), 0, 0, cv::INTER_AREA);
  return small;
}

double Median(std::vector<float>& v) {
  auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double FlowMedian(const cv::Mat& a, const cv::Mat& b, const OpticalFlowMotionOptions& o) {
  cv::Mat flow;
  cv::calcOpticalFlowFarneback(a, b, flow, 0.5, o.levels, o.window, 3, 5, 1.1, 0);
  std::vector<float> dx;
  dx.reserve(flow.total());
  for (int r = 0; r < flow.rows; ++r)
    for (int c = 0; c < flow.cols; ++c) dx.push_back(flow.at<cv::Vec2f>(r, c)[0]);
  const float shift = o.remove_rotation ? float(Median(dx)) : 0.0f;
  std::vector<float> length;
  length.reserve(flow.total());
  for (int r = 0; r < flow.rows; ++r)
    for (int c = 0; c < flow.cols; ++c) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(r, c);
      length.push_back(std::hypot(f[0] - shift, f[1]));
    }
  return Median(length);
}

}  // namespace

void OpticalFlowMotionOptions::Check() const {
  const char* o = "OpticalFlowMotionOptions";
  CheckOption(width >= 16, o, "width", "must be >= 16", width);
  CheckOption(height >= 8, o, "height", "must be >= 8", height);
  CheckOption(threshold >= 0, o, "threshold", "must be >= 0", threshold);
  CheckOption(levels >= 1 && levels <= 6, o, "levels", "must be in 1..6", levels);
  CheckOption(window >= 3 && window <= 255, o, "window", "must be 3..255", window);
}

double MedianFlowLength(const cv::Mat& previous, const cv::Mat& current,
                        const OpticalFlowMotionOptions& options) {
  options.Check();
  return FlowMedian(SmallGrey(previous, options), SmallGrey(current, options), options);
}

OpticalFlowMotion::OpticalFlowMotion(const OpticalFlowMotionOptions& options) : options_(options) {
  options_.Check();
}

std::optional<bool> OpticalFlowMotion::Update(const cv::Mat& frame) {
  cv::Mat small = SmallGrey(frame, options_);
  std::optional<bool> moving;
  if (!previous_.empty()) {
    last_median_ = FlowMedian(previous_, small, options_);
    moving = last_median_ > options_.threshold;
  }
  previous_ = small;
  return moving;
}

}  // namespace slowmark::binary
