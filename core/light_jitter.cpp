#include "core/light_jitter.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace slowmark {

cv::Mat LightJitter(const cv::Mat& image, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat gains(3, 3, CV_32F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) gains.at<float>(r, c) = float(rng.uniform(0.55, 1.45));
  cv::Mat field;
  cv::resize(gains, field, image.size(), 0, 0, cv::INTER_CUBIC);
  const double gamma = std::exp(rng.uniform(std::log(0.67), std::log(1.5)));
  cv::Mat f;
  image.convertTo(f, CV_32F, 1.0 / 255);
  std::vector<cv::Mat> channels;
  cv::split(f, channels);
  for (cv::Mat& c : channels) {
    c = c.mul(field);
    cv::max(c, 0, c);
    cv::pow(c, gamma, c);
  }
  cv::merge(channels, f);
  cv::Mat out;
  f.convertTo(out, CV_8U, 255);
  return out;
}

}  // namespace slowmark
