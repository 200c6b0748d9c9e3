// core/light_jitter.h: deterministic per seed, smooth, the same size and type.
#include "core/light_jitter.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

namespace slowmark {
namespace {

TEST(LightJitter, DeterministicPerSeedAndSmooth) {
  cv::Mat view(60, 60, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat a = LightJitter(view, 3), b = LightJitter(view, 3), c = LightJitter(view, 4);
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0);
  // A smooth gain field: a flat view comes out uneven, but without sharp edges.
  double lo, hi;
  cv::minMaxLoc(a.reshape(1), &lo, &hi);
  EXPECT_GT(hi - lo, 5);
  cv::Mat grad;
  cv::Sobel(a, grad, CV_32F, 1, 0);
  double glo, ghi;
  const cv::Mat magnitude = cv::abs(grad);
  cv::minMaxLoc(magnitude.reshape(1), &glo, &ghi);
  EXPECT_LT(ghi, 4 * 20.0);  // Sobel is 4x a step: no step of 20 grey levels or more (a hard edge)
  // A grey image stays grey (one field for every channel), and a one-channel image works too.
  const cv::Mat grey_out = LightJitter(cv::Mat(40, 80, CV_8UC1, cv::Scalar(90)), 7);
  EXPECT_EQ(grey_out.type(), CV_8UC1);
  EXPECT_EQ(grey_out.size(), cv::Size(80, 40));
  std::vector<cv::Mat> ch;
  cv::split(a, ch);
  EXPECT_EQ(cv::norm(ch[0], ch[1], cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ch[1], ch[2], cv::NORM_INF), 0);
}

}  // namespace
}  // namespace slowmark
