// Synthetic landmark-like views for the sfa benchmarks (bench/sfa_bench.cpp and, through the
// files it exports, bench/sfa_mdp_speed.py): a camera moving over a 2 m × 2 m area in front of a
// textured wall. Views are crops of one smooth random texture, shifted by the lateral position
// and scaled by the distance, resized to size × size pixels (8-bit grey). Deterministic.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace slowmark::sfa::bench {

struct BenchViews {
  std::vector<cv::Mat> views;       // CV_8UC1, size × size
  std::vector<cv::Point2d> positions;  // camera (x, y), metres
};

inline cv::Mat BenchTexture(unsigned seed) {
  cv::Mat texture = cv::Mat::zeros(1400, 1400, CV_32F);
  cv::RNG rng(seed);
  for (double sigma : {4.0, 10.0, 24.0}) {
    cv::Mat noise(texture.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma);
    cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
    texture += noise;
  }
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  texture.convertTo(out, CV_8U);
  return out;
}

// A smooth random walk of `frames` views (one sequence).
inline BenchViews MakeBenchViews(int frames, int size, unsigned seed) {
  static const cv::Mat texture = BenchTexture(17);
  std::mt19937 rng(seed);
  std::normal_distribution<double> turn(0.0, 0.35);
  std::uniform_real_distribution<double> uniform(0, 1);
  double x = -1 + 2 * uniform(rng), y = 2 + 2 * uniform(rng), heading = 2 * M_PI * uniform(rng);
  const double step = 0.03, px_per_m = 150.0;
  BenchViews out;
  for (int i = 0; i < frames; ++i) {
    const double side = y * px_per_m;  // field of view 1 m per metre of distance
    const double cx = 700 + x * px_per_m, cy = 700;
    const double s = size / side;
    cv::Matx23d affine(s, 0, size / 2.0 - s * cx, 0, s, size / 2.0 - s * cy);
    cv::Mat view;
    cv::warpAffine(texture, view, affine, cv::Size(size, size), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    out.views.push_back(view);
    out.positions.emplace_back(x, y);
    heading += turn(rng);
    x += step * std::cos(heading);
    y += step * std::sin(heading);
    if (x < -1 || x > 1) heading = M_PI - heading, x = std::clamp(x, -1.0, 1.0);
    if (y < 2 || y > 4) heading = -heading, y = std::clamp(y, 2.0, 4.0);
  }
  return out;
}

}  // namespace slowmark::sfa::bench
