#include "sfa/fourier.h"

#include <opencv2/imgproc.hpp>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "core/parallel_for.h"

namespace slowmark::sfa {

void FourierOptions::Check() const {
  CheckOption(num_frequencies >= 1 && num_frequencies <= 100000, "FourierOptions", "num_frequencies",
              "must be 1..100000", num_frequencies);
  CheckOption(first_frequency >= 0 && first_frequency <= 100000, "FourierOptions", "first_frequency",
              "must be 0..100000", first_frequency);
  CheckOption(rows >= 0 && rows <= kMaxImageSide, "FourierOptions", "rows", "must be 0..100000 (0 = keep)", rows);
}

namespace {
// The panorama as float64, values in [0, 1] for 8-bit input, grey if requested, resampled rows.
cv::Mat Prepare(const cv::Mat& panorama, const FourierOptions& options) {
  if (panorama.empty()) throw Error("Fourier features: empty panorama");
  if (panorama.channels() != 1 && panorama.channels() != 3)
    throw Error("Fourier features: panorama has " + std::to_string(panorama.channels()) +
                " channels, expected 1 or 3");
  cv::Mat image = panorama;
  if (options.grey && image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  cv::Mat real;
  const double scale = image.depth() == CV_8U ? 1.0 / 255.0 : image.depth() == CV_16U ? 1.0 / 65535.0 : 1.0;
  image.convertTo(real, CV_MAKETYPE(CV_64F, image.channels()), scale);
  if (options.rows > 0 && options.rows != real.rows)
    cv::resize(real, real, cv::Size(real.cols, options.rows), 0, 0, cv::INTER_AREA);
  return real;
}
}  // namespace

int FourierFeatureDim(int image_rows, int channels, const FourierOptions& options) {
  const int rows = options.rows > 0 ? options.rows : image_rows;
  const int used_channels = options.grey ? 1 : channels;
  return rows * used_channels * options.num_frequencies;
}

Eigen::RowVectorXd FourierFeatures(const cv::Mat& panorama, const FourierOptions& options) {
  options.Check();
  const cv::Mat real = Prepare(panorama, options);
  const int width = real.cols;
  const int last = options.first_frequency + options.num_frequencies - 1;
  if (last > width / 2)
    throw Error("Fourier features: frequency " + std::to_string(last) + " needs a panorama at least " +
                std::to_string(2 * last) + " pixels wide, got " + std::to_string(width));
  std::vector<cv::Mat> channels;
  cv::split(real, channels);
  const int k0 = options.first_frequency, nk = options.num_frequencies;
  Eigen::RowVectorXd features(real.rows * int(channels.size()) * nk);
  int at = 0;
  std::vector<cv::Mat> spectra(channels.size());
  for (size_t c = 0; c < channels.size(); ++c)
    cv::dft(channels[c], spectra[c], cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  for (int r = 0; r < real.rows; ++r) {
    for (size_t c = 0; c < spectra.size(); ++c) {
      const cv::Vec2d* row = spectra[c].ptr<cv::Vec2d>(r);
      for (int k = k0; k < k0 + nk; ++k) features(at++) = std::hypot(row[k][0], row[k][1]) / width;
    }
  }
  return features;
}

RowMatrix FourierFeatureMatrix(const std::vector<cv::Mat>& panoramas, const FourierOptions& options, int threads) {
  options.Check();
  if (panoramas.empty()) return RowMatrix(0, 0);
  const Eigen::RowVectorXd first = FourierFeatures(panoramas.front(), options);
  RowMatrix out(Eigen::Index(panoramas.size()), first.size());
  out.row(0) = first;
  ParallelFor(int(panoramas.size()) - 1, threads, [&](int i) {
    const Eigen::RowVectorXd f = FourierFeatures(panoramas[size_t(i) + 1], options);
    if (f.size() != out.cols())
      throw Error("Fourier features: panorama " + std::to_string(i + 1) + " differs in size from panorama 0");
    out.row(i + 1) = f;
  });
  return out;
}

}  // namespace slowmark::sfa
