#include "localize/binary/gist.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"

namespace slowmark::binary {
namespace {

// A sinusoidal grating with wave vector angle `angle` (rad; x right, y down) and `frequency`
// cycles per pixel, 8-bit, mean 128. On a circular image the x frequency is rounded to whole
// cycles per width so that the grating wraps around without a seam.
cv::Mat Grating(int w, int h, double frequency, double angle, bool circular) {
  double fx = frequency * std::cos(angle), fy = frequency * std::sin(angle);
  if (circular) fx = std::round(fx * w) / w;
  cv::Mat img(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(128 + 90 * std::cos(2 * kPi * (fx * x + fy * y)));
  return img;
}

// Energy per (scale, orientation), summed over the grid.
Eigen::MatrixXd ChannelEnergy(const GistExtractor& g, const Eigen::VectorXd& v) {
  const GistOptions& o = g.options();
  const int per = o.Dimension() / (o.scales * o.orientations);
  Eigen::MatrixXd e(o.scales, o.orientations);
  for (int s = 0; s < o.scales; ++s)
    for (int k = 0; k < o.orientations; ++k)
      e(s, k) = v.segment((s * o.orientations + k) * per, per).sum();
  return e;
}

TEST(Gist, DefaultsPassCheckAndGive512Dimensions) {
  GistOptions o;
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.Dimension(), 512);
  EXPECT_EQ(GistExtractor(o).Compute(cv::Mat(60, 360, CV_8UC3, cv::Scalar(90, 120, 60))).size(), 512);
  o.sectors = 3;
  EXPECT_THROW(o.Check(), UsageError);
}

// Orientation selectivity (as the reference's Gabor bank): a grating at filter k's peak
// orientation and scale s's peak frequency excites orientation k most within scale s.
TEST(Gist, OrientationSelectivityOnGratings) {
  for (const bool circular : {false, true}) {
    GistOptions o;
    o.width = 128;
    o.height = 128;
    o.circular = circular;
    const GistExtractor g(o);
    for (int s = 0; s < 3; ++s)
      for (int k = 0; k < o.orientations; ++k) {
        const cv::Mat img = Grating(128, 128, g.PeakFrequency(s), g.PeakAngle(k), circular);
        const Eigen::MatrixXd e = ChannelEnergy(g, g.Compute(img));
        Eigen::Index best = 0;
        e.row(s).maxCoeff(&best);
        EXPECT_EQ(best, k) << "scale " << s << " orientation " << k << " circular " << circular;
        // Selective: the orthogonal orientation responds much less.
        const int orth = (k + o.orientations / 2) % o.orientations;
        EXPECT_LT(e(s, orth), 0.5 * e(s, k));
      }
  }
}

// The prefilter (log, whitening, local contrast normalization) makes GIST nearly invariant to
// a global brightness scaling, as in the reference.
TEST(Gist, InvariantToBrightnessScaling) {
  cv::Mat img(64, 256, CV_8U);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> u(40, 200);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<uint8_t>(y, x) = uint8_t(u(rng));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  cv::rectangle(img, cv::Rect(40, 10, 60, 30), cv::Scalar(230), cv::FILLED);
  const GistExtractor g;
  const Eigen::VectorXd a = g.Compute(img);
  cv::Mat darker;
  img.convertTo(darker, CV_8U, 0.6);
  const Eigen::VectorXd b = g.Compute(darker);
  const double rel = (a - b).norm() / a.norm();
  EXPECT_LT(rel, 0.08);
  // Not trivially constant: a different image is far away.
  cv::Mat other;
  cv::flip(img, other, 0);
  EXPECT_GT((a - g.Compute(other)).norm() / a.norm(), 3 * rel);
}

// The sector variant does not change when the panorama turns by whole sectors (yaw).
TEST(Gist, SectorVariantIsYawInvariant) {
  GistOptions o;
  o.sectors = 8;
  const GistExtractor g(o);
  cv::Mat img(64, 256, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::Mat turned;
  cv::hconcat(img.colRange(96, 256), img.colRange(0, 96), turned);  // 3 sectors of 32 px
  const Eigen::VectorXd a = g.Compute(img), b = g.Compute(turned);
  EXPECT_EQ(a.size(), 4 * 5 * 32);
  EXPECT_LT((a - b).norm() / a.norm(), 1e-4);
  // The plain grid is not invariant.
  const GistExtractor plain;
  EXPECT_GT((plain.Compute(img) - plain.Compute(turned)).norm() / plain.Compute(img).norm(), 0.02);
}

}  // namespace
}  // namespace slowmark::binary
