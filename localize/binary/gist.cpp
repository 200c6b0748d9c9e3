#include "localize/binary/gist.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark::binary {
namespace {

constexpr double kPrefilterPad = 5;  // px, the reference's padding in prefilt.m

// Signed frequency of FFT bin k of n, cycles per pixel.
double BinFrequency(int k, int n) { return (k < (n + 1) / 2 ? k : k - n) / double(n); }

// Multiplies a complex spectrum (CV_32FC2) by a real filter (CV_32F) into `out`.
void MultiplyByReal(const cv::Mat& spectrum, const cv::Mat& filter, cv::Mat& out) {
  out.create(spectrum.size(), CV_32FC2);
  for (int r = 0; r < spectrum.rows; ++r) {
    const cv::Vec2f* s = spectrum.ptr<cv::Vec2f>(r);
    const float* f = filter.ptr<float>(r);
    cv::Vec2f* o = out.ptr<cv::Vec2f>(r);
    for (int c = 0; c < spectrum.cols; ++c) o[c] = s[c] * f[c];
  }
}

// Pads `image` to rows × cols: `top`/`left` rows/cols before (symmetric), the rest after;
// horizontally circular when `circular`.
cv::Mat Pad(const cv::Mat& image, int rows, int cols, int top, int left, bool circular) {
  cv::Mat out;
  const int bottom = rows - image.rows - top, right = cols - image.cols - left;
  SLOWMARK_CHECK(bottom >= 0 && right >= 0 && top >= 0 && left >= 0) << "bad padding";
  if (circular) {
    cv::Mat vertical;
    cv::copyMakeBorder(image, vertical, top, bottom, 0, 0, cv::BORDER_REFLECT);
    cv::copyMakeBorder(vertical, out, 0, 0, left, right, cv::BORDER_WRAP);
  } else {
    cv::copyMakeBorder(image, out, top, bottom, left, right, cv::BORDER_REFLECT);
  }
  return out;
}

}  // namespace

void GistOptions::Check() const {
  const char* o = "GistOptions";
  CheckOption(width >= 16 && width <= 4096, o, "width", "must be in 16..4096", width);
  CheckOption(height >= 16 && height <= 4096, o, "height", "must be in 16..4096", height);
  CheckOption(scales >= 1 && scales <= 8, o, "scales", "must be in 1..8", scales);
  CheckOption(orientations >= 1 && orientations <= 32, o, "orientations", "must be in 1..32",
              orientations);
  CheckOption(grid_rows >= 1 && grid_rows <= height, o, "grid_rows", "must be in 1..height",
              grid_rows);
  CheckOption(grid_cols >= 1 && grid_cols <= width, o, "grid_cols", "must be in 1..width",
              grid_cols);
  CheckOption(sectors == 0 || (sectors >= 2 && sectors % 2 == 0 && sectors <= width), o,
              "sectors", "must be 0 or an even number in 2..width", sectors);
  CheckOption(sectors == 0 || circular, o, "sectors", "needs circular = true", sectors);
  CheckOption(prefilter_fc > 0 && std::isfinite(prefilter_fc), o, "prefilter_fc",
              "must be > 0", prefilter_fc);
  CheckOption(boundary_extension >= 0 && boundary_extension <= height, o, "boundary_extension",
              "must be in 0..height", boundary_extension);
}

int GistOptions::Dimension() const {
  const int filters = scales * orientations;
  if (sectors > 0) return filters * grid_rows * (sectors / 2 + 1);
  return filters * grid_rows * grid_cols;
}

GistExtractor::GistExtractor(const GistOptions& options) : options_(options) {
  options_.Check();
  const int w = options_.width, h = options_.height;
  // Prefilter Gaussian (reference prefilt.m), on a symmetric 5-px pad.
  pre_pad_rows_ = int(kPrefilterPad);
  pre_pad_cols_ = options_.circular ? 0 : int(kPrefilterPad);
  pre_rows_ = cv::getOptimalDFTSize(h + 2 * pre_pad_rows_);
  pre_cols_ = options_.circular ? w : cv::getOptimalDFTSize(w + 2 * pre_pad_cols_);
  const double s1 = options_.prefilter_fc / std::sqrt(std::log(2.0));
  prefilter_gauss_.create(pre_rows_, pre_cols_, CV_32F);
  for (int r = 0; r < pre_rows_; ++r)
    for (int c = 0; c < pre_cols_; ++c) {
      const double fy = BinFrequency(r, pre_rows_) * 256, fx = BinFrequency(c, pre_cols_) * 256;
      prefilter_gauss_.at<float>(r, c) = float(std::exp(-(fx * fx + fy * fy) / (s1 * s1)));
    }
  // Gabor bank (reference createGabor.m) on the padded size.
  pad_rows_ = options_.boundary_extension;
  pad_cols_ = options_.circular ? 0 : options_.boundary_extension;
  fft_rows_ = cv::getOptimalDFTSize(h + 2 * pad_rows_);
  fft_cols_ = options_.circular ? w : cv::getOptimalDFTSize(w + 2 * pad_cols_);
  const int n = options_.orientations;
  for (int s = 0; s < options_.scales; ++s) {
    const double f0 = PeakFrequency(s), b = 16.0 * n * n / (32.0 * 32.0);
    for (int o = 0; o < n; ++o) {
      const double theta = kPi * o / n;
      cv::Mat g(fft_rows_, fft_cols_, CV_32F);
      for (int r = 0; r < fft_rows_; ++r)
        for (int c = 0; c < fft_cols_; ++c) {
          const double fy = BinFrequency(r, fft_rows_), fx = BinFrequency(c, fft_cols_);
          const double fr = std::hypot(fx, fy);
          double tr = std::atan2(fy, fx) + theta;
          if (tr < -kPi) tr += 2 * kPi;
          if (tr > kPi) tr -= 2 * kPi;
          g.at<float>(r, c) = float(
              std::exp(-10 * 0.35 * (fr / f0 - 1) * (fr / f0 - 1) - 2 * b * kPi * tr * tr));
        }
      filters_.push_back(g);
    }
  }
}

double GistExtractor::PeakFrequency(int scale) const { return 0.3 / std::pow(1.85, scale); }

double GistExtractor::PeakAngle(int orientation) const {
  // The filter peaks where atan2(fy, fx) = −θ_j.
  return -kPi * orientation / options_.orientations;
}

cv::Mat GistExtractor::Prefilter(const cv::Mat& grey) const {
  SLOWMARK_CHECK(grey.type() == CV_32F && grey.cols == options_.width &&
                 grey.rows == options_.height)
      << "Prefilter expects a float image of the configured size";
  cv::Mat logged;
  cv::log(grey + 1.0f, logged);
  cv::Mat padded = Pad(logged, pre_rows_, pre_cols_, pre_pad_rows_, pre_pad_cols_,
                       options_.circular);
  cv::Mat spectrum, filtered, low;
  cv::dft(padded, spectrum, cv::DFT_COMPLEX_OUTPUT);
  MultiplyByReal(spectrum, prefilter_gauss_, filtered);
  cv::idft(filtered, low, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  cv::Mat whitened = padded - low;
  cv::Mat squared = whitened.mul(whitened), local;
  cv::dft(squared, spectrum, cv::DFT_COMPLEX_OUTPUT);
  MultiplyByReal(spectrum, prefilter_gauss_, filtered);
  cv::idft(filtered, local, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  local = cv::abs(local);
  cv::sqrt(local, local);
  cv::Mat normalized = whitened / (local + 0.2f);
  return normalized(cv::Rect(pre_pad_cols_, pre_pad_rows_, options_.width, options_.height))
      .clone();
}

Eigen::VectorXd GistExtractor::Compute(const cv::Mat& image) const {
  SLOWMARK_CHECK(!image.empty() && image.depth() == CV_8U &&
                 (image.channels() == 1 || image.channels() == 3))
      << "GIST expects an 8-bit grey or BGR image";
  cv::Mat grey, resized, grey_f;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  cv::resize(grey, resized, cv::Size(options_.width, options_.height), 0, 0, cv::INTER_AREA);
  resized.convertTo(grey_f, CV_32F);
  const cv::Mat pre = Prefilter(grey_f);
  const cv::Mat padded = Pad(pre, fft_rows_, fft_cols_, pad_rows_, pad_cols_, options_.circular);
  cv::Mat spectrum, product, response;
  cv::dft(padded, spectrum, cv::DFT_COMPLEX_OUTPUT);

  const int w = options_.width, h = options_.height, rows = options_.grid_rows;
  const int cols = options_.sectors > 0 ? options_.sectors : options_.grid_cols;
  Eigen::VectorXd out(options_.Dimension());
  Eigen::MatrixXd blocks(rows, cols);
  Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(rows, cols);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) counts(y * rows / h, x * cols / w) += 1;
  int at = 0;
  for (const cv::Mat& filter : filters_) {
    MultiplyByReal(spectrum, filter, product);
    cv::idft(product, response, cv::DFT_COMPLEX_OUTPUT | cv::DFT_SCALE);
    blocks.setZero();
    for (int y = 0; y < h; ++y) {
      const cv::Vec2f* p = response.ptr<cv::Vec2f>(y + pad_rows_) + pad_cols_;
      const int br = y * rows / h;
      for (int x = 0; x < w; ++x)
        blocks(br, x * cols / w) += std::sqrt(p[x][0] * p[x][0] + p[x][1] * p[x][1]);
    }
    blocks.array() /= counts.array();
    if (options_.sectors == 0) {
      for (int c = 0; c < cols; ++c)
        for (int r = 0; r < rows; ++r) out[at++] = blocks(r, c);
    } else {
      // |DFT| over the sectors of each grid row: invariant to circular shifts (yaw).
      for (int k = 0; k <= cols / 2; ++k)
        for (int r = 0; r < rows; ++r) {
          double re = 0, im = 0;
          for (int c = 0; c < cols; ++c) {
            const double a = -2 * kPi * k * c / cols;
            re += blocks(r, c) * std::cos(a);
            im += blocks(r, c) * std::sin(a);
          }
          out[at++] = std::hypot(re, im) / cols;
        }
    }
  }
  SLOWMARK_CHECK(at == out.size()) << "GIST dimension mismatch";
  return out;
}

Eigen::MatrixXd ComputeRecordingGist(const Recording& recording, const GistOptions& options,
                                     const std::string& label) {
  const GistExtractor extractor(options);
  const int n = int(recording.frames.size());
  Eigen::MatrixXd gist(n, extractor.dimension());
  Progress progress(label, n, DefaultProgressOptions());
  std::string first_error;
  cv::Mutex mutex;
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      try {
        gist.row(i) = extractor.Compute(recording.LoadImage(size_t(i))).transpose();
      } catch (const std::exception& e) {
        cv::AutoLock lock(mutex);
        if (first_error.empty()) first_error = e.what();
      }
      progress.Advance();
    }
  });
  progress.Finish();
  if (!first_error.empty()) throw Error(first_error);
  return gist;
}

}  // namespace slowmark::binary
