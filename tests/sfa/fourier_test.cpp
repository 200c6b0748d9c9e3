#include "sfa/fourier.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace slowmark::sfa {
namespace {

cv::Mat RandomPanorama(int rows, int cols, int type, unsigned seed) {
  cv::Mat image(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  return image;
}

cv::Mat ShiftColumns(const cv::Mat& image, int shift) {
  cv::Mat out(image.size(), image.type());
  for (int c = 0; c < image.cols; ++c) image.col(c).copyTo(out.col((c + shift) % image.cols));
  return out;
}

TEST(FourierOptions, DefaultsPassCheck) { EXPECT_NO_THROW(FourierOptions{}.Check()); }

TEST(FourierFeatures, InvariantToYaw) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    const cv::Mat panorama = RandomPanorama(24, 360, type, 3);
    FourierOptions options;
    options.num_frequencies = 12;
    options.grey = false;
    const Eigen::RowVectorXd base = FourierFeatures(panorama, options);
    EXPECT_EQ(base.size(), FourierFeatureDim(24, panorama.channels(), options));
    for (int shift : {1, 17, 90, 359}) {
      const Eigen::RowVectorXd moved = FourierFeatures(ShiftColumns(panorama, shift), options);
      EXPECT_LT((moved - base).cwiseAbs().maxCoeff(), 1e-6) << "shift " << shift;
    }
  }
}

TEST(FourierFeatures, SeeContentChanges) {
  const cv::Mat a = RandomPanorama(8, 64, CV_8UC1, 1), b = RandomPanorama(8, 64, CV_8UC1, 2);
  const FourierOptions options;
  EXPECT_GT((FourierFeatures(a, options) - FourierFeatures(b, options)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(FourierFeatures, MatchesDirectDft) {
  cv::Mat row(1, 16, CV_64FC1);
  for (int u = 0; u < 16; ++u) row.at<double>(0, u) = std::cos(2 * M_PI * 3 * u / 16.0) + 0.5;
  FourierOptions options;
  options.num_frequencies = 5;
  const Eigen::RowVectorXd f = FourierFeatures(row, options);
  EXPECT_NEAR(f(0), 0.5, 1e-12);   // mean
  EXPECT_NEAR(f(3), 0.5, 1e-12);   // |F_3| / width = amplitude / 2
  EXPECT_NEAR(f(1), 0.0, 1e-12);
}

TEST(FourierFeatures, RowResamplingAndMatrix) {
  std::vector<cv::Mat> panoramas = {RandomPanorama(40, 128, CV_8UC3, 4), RandomPanorama(40, 128, CV_8UC3, 5)};
  FourierOptions options;
  options.rows = 10;
  const RowMatrix m = FourierFeatureMatrix(panoramas, options, 2);
  ASSERT_EQ(m.rows(), 2);
  EXPECT_EQ(m.cols(), 10 * 8);
  EXPECT_EQ(m.row(1), FourierFeatures(panoramas[1], options));
}

TEST(FourierFeatures, TooNarrowPanoramaThrows) {
  FourierOptions options;
  options.num_frequencies = 10;
  EXPECT_THROW(FourierFeatures(RandomPanorama(4, 12, CV_8UC1, 1), options), Error);
  EXPECT_THROW(FourierFeatures(cv::Mat(), options), Error);
}

}  // namespace
}  // namespace slowmark::sfa
