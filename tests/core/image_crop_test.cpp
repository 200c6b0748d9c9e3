#include "core/image_crop.h"

#include <gtest/gtest.h>

namespace slowmark {
namespace {

// A 3 x 5 image whose pixel (r, c) holds 10 r + c, in `channels` channels of the same value.
cv::Mat Numbered(int channels) {
  cv::Mat m(3, 5, CV_8UC(channels));
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      for (int k = 0; k < channels; ++k) m.ptr<uchar>(r)[c * channels + k] = uchar(10 * r + c);
  return m;
}

int At(const cv::Mat& m, int r, int c) { return m.ptr<uchar>(r)[c * m.channels()]; }

TEST(CropWrapped, InsideIsAPlainCrop) {
  const cv::Mat crop = CropWrapped(Numbered(1), 1, 1, 3, 2, false);
  ASSERT_EQ(crop.size(), cv::Size(3, 2));
  EXPECT_EQ(At(crop, 0, 0), 11);
  EXPECT_EQ(At(crop, 1, 2), 23);
}

TEST(CropWrapped, PanoramaColumnsWrapAcrossTheSeam) {
  for (int channels : {1, 3}) {
    const cv::Mat crop = CropWrapped(Numbered(channels), 3, 0, 9, 1, true);  // columns 3 4 0 1 2 3 4 0 1
    ASSERT_EQ(crop.type(), CV_8UC(channels));
    const int expected[9] = {3, 4, 0, 1, 2, 3, 4, 0, 1};
    for (int c = 0; c < 9; ++c) EXPECT_EQ(At(crop, 0, c), expected[c]) << c;
    EXPECT_EQ(At(CropWrapped(Numbered(channels), -2, 0, 1, 1, true), 0, 0), 3);
  }
}

TEST(CropWrapped, PinholeColumnsAndAllRowsAreClamped) {
  const cv::Mat crop = CropWrapped(Numbered(1), -2, -1, 9, 5, false);
  const int expected[9] = {0, 0, 0, 1, 2, 3, 4, 4, 4};
  for (int c = 0; c < 9; ++c) {
    EXPECT_EQ(At(crop, 0, c), expected[c]) << c;       // row -1 repeats row 0
    EXPECT_EQ(At(crop, 4, c), 20 + expected[c]) << c;  // row 3 repeats row 2
  }
  EXPECT_EQ(At(CropWrapped(Numbered(1), 0, 5, 1, 1, true), 0, 0), 20);  // rows never wrap
}

}  // namespace
}  // namespace slowmark
