// Fourier features of panoramas, the input of the whole-image Fourier-SFA baseline
// (ICIAP §4: "we extract Fourier features to obtain the localization results for SFA
// localization on complete images, as in [9]"; docs/design.md §5).
//
// A panorama's columns span 360° of azimuth, so a change of yaw circularly shifts every row.
// The magnitude of a row's discrete Fourier transform along the azimuth is invariant to such
// a shift; keeping the lowest frequencies gives a compact yaw-invariant descriptor.
//
// Features, for each channel c and each (possibly vertically resampled) row r:
//   |F_k(r, c)| / width for k = first_frequency .. first_frequency + num_frequencies − 1,
// where F_k = Σ_u row[u]·exp(−2πi·k·u/width) and pixel values are scaled to [0, 1]
// (8-bit images are divided by 255; float images are used as they are).
// Order: row-major over (row, channel, k). Computed in float64, so a circular shift by whole
// pixels changes them only by rounding (far below 1e-6).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "sfa/linear_sfa.h"

namespace slowmark::sfa {

struct FourierOptions {
  int num_frequencies = 8;   // DFT bins kept per row (>= 1, <= width / 2 + 1 − first_frequency); max 100000
  int first_frequency = 0;   // lowest bin kept (0 = the row mean, which is also yaw invariant); max 100000
  int rows = 0;              // rows after vertical area resampling (0 = keep the image's rows); max 100000
  bool grey = true;          // convert colour panoramas to grey first (false: every channel)
  void Check() const;
};

// Number of features for a panorama with `image_rows` rows and `channels` channels.
int FourierFeatureDim(int image_rows, int channels, const FourierOptions& options);

// Features of one panorama (8-bit or float, 1 or 3 channels). Throws Error on an empty image or
// when the width does not hold the requested frequencies.
Eigen::RowVectorXd FourierFeatures(const cv::Mat& panorama, const FourierOptions& options);

// Features of many panoramas, one row each (multi-threaded; threads <= 0: all cores).
RowMatrix FourierFeatureMatrix(const std::vector<cv::Mat>& panoramas, const FourierOptions& options,
                               int threads = 0);

}  // namespace slowmark::sfa
