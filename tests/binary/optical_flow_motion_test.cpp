#include "localize/binary/optical_flow_motion.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace slowmark::binary {
namespace {

cv::Mat Texture(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8U);
  cv::RNG rng(static_cast<uint64_t>(seed));
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

TEST(OpticalFlowMotion, DefaultsPassCheck) { EXPECT_NO_THROW(OpticalFlowMotionOptions{}.Check()); }

// A turn in place shifts a panorama sideways: with remove_rotation it is "not moving";
// a zoom (the view expanding, as when driving towards a wall) is "moving".
TEST(OpticalFlowMotion, TurningIsNotMovingButExpansionIs) {
  const cv::Mat base = Texture(480, 80, 1);
  cv::Mat turned;
  cv::hconcat(base.colRange(6, 480), base.colRange(0, 6), turned);  // 3 px at width 240
  cv::Mat zoomed;
  const cv::Mat affine = cv::getRotationMatrix2D(cv::Point2f(240, 40), 0, 1.06);
  cv::warpAffine(base, zoomed, affine, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  OpticalFlowMotionOptions o;
  EXPECT_LT(MedianFlowLength(base, turned, o), o.threshold);
  EXPECT_GT(MedianFlowLength(base, zoomed, o), o.threshold);
  OpticalFlowMotionOptions keep = o;
  keep.remove_rotation = false;
  EXPECT_GT(MedianFlowLength(base, turned, keep), 2.0);
  OpticalFlowMotion motion(o);
  EXPECT_FALSE(motion.Update(base).has_value());
  EXPECT_EQ(motion.Update(base), std::optional<bool>(false));  // still
  EXPECT_EQ(motion.Update(zoomed), std::optional<bool>(true));
}

}  // namespace
}  // namespace slowmark::binary
