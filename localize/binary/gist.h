// GIST scene descriptor (ICRA 2010 §III-B; Oliva & Torralba, IJCV 2001; the reference
// implementation LMgist.m / prefilt.m / createGabor.m of Torralba's toolbox).
//
// Why: a compact global descriptor of a whole panorama, the input of the binary codes.
//
// Pipeline (per image, grey levels 0..255 after resizing to width × height):
//   1. prefilter (reference `prefilt`): log(1 + I); whitening I − G*I with the Gaussian
//      G(f) = exp(−|f|² / s²), s = fc / sqrt(ln 2); local contrast normalization
//      I / (0.2 + sqrt(|G * I²|)). fc is in cycles per 256 px (the reference image size).
//   2. Gabor bank (reference `createGabor`): scales × orientations filters in the frequency
//      domain, G(f, θ) = exp(−10·0.35·(|f|/f0 − 1)² − 2·b·π·(θ + θ_j)²), f0 = 0.3 / 1.85^s
//      cycles/pixel, b = 16·n²/32² for n orientations, θ_j = π·j / n.
//      The image is padded by `boundary_extension` pixels (symmetric), or only vertically
//      when `circular` (a 360° panorama wraps around in azimuth, so the FFT is exact there).
//   3. |response| averaged over a grid_rows × grid_cols grid: filter-major, then grid
//      column-major (the reference's g = [g; v(:)]). 4 scales × 8 orientations × 4 × 4 = 512.
//
// Panorama variant (`sectors` > 0): the grid has `sectors` azimuth columns; for every filter and
// grid row the sector energies are replaced by the magnitudes of their DFT over the sectors
// (sectors / 2 + 1 values). A yaw rotation circularly shifts the sectors, so the descriptor
// does not change with the robot's heading (exactly for shifts by whole sectors).
//
// Units: output values are mean filter magnitudes of the normalized image (dimensionless).
// Thread-safe: a GistExtractor is immutable after construction; Compute() may run in parallel.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/recording.h"

namespace slowmark::binary {

struct GistOptions {
  int width = 256;                 // px, images are resized to width × height first
  int height = 64;                 // px
  int scales = 4;                  // number of Gabor scales
  int orientations = 8;            // orientations per scale
  int grid_rows = 4;               // blocks vertically
  int grid_cols = 4;               // blocks horizontally (ignored when sectors > 0)
  int sectors = 0;                 // > 0: yaw-invariant panorama variant with this many azimuth sectors (even)
  double prefilter_fc = 4;         // whitening cut-off, cycles per 256 px (reference default 4)
  int boundary_extension = 16;     // px of symmetric padding before the Gabor bank
  bool circular = true;            // the image wraps around horizontally (360° panorama)
  void Check() const;
  int Dimension() const;           // length of the descriptor
};

class GistExtractor {
 public:
  explicit GistExtractor(const GistOptions& options = {});
  const GistOptions& options() const { return options_; }
  int dimension() const { return options_.Dimension(); }
  // 8-bit grey or BGR image of any size (resized to width × height).
  Eigen::VectorXd Compute(const cv::Mat& image) const;
  // The prefiltered image (step 1), float, width × height; exposed for tests.
  cv::Mat Prefilter(const cv::Mat& grey_0_255) const;
  // Peak frequency (cycles/pixel) and wave-vector angle (rad, image x right, y down) of
  // filter s * orientations + o; for tests and docs.
  double PeakFrequency(int scale) const;
  double PeakAngle(int orientation) const;

 private:
  GistOptions options_;
  int pad_rows_ = 0, pad_cols_ = 0;   // Gabor padding
  int fft_rows_ = 0, fft_cols_ = 0;   // Gabor FFT size
  std::vector<cv::Mat> filters_;      // CV_32F, fft_rows_ × fft_cols_, one per filter
  int pre_rows_ = 0, pre_cols_ = 0;   // prefilter FFT size
  int pre_pad_rows_ = 0, pre_pad_cols_ = 0;
  cv::Mat prefilter_gauss_;           // CV_32F, pre_rows_ × pre_cols_
};

// GIST of every frame of a recording (rows = frames), in parallel over frames with progress.
Eigen::MatrixXd ComputeRecordingGist(const Recording& recording, const GistOptions& options,
                                     const std::string& label = "gist");

}  // namespace slowmark::binary
