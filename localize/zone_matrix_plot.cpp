#include "localize/zone_matrix_plot.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "localize/plot.h"

namespace slowmark {

cv::Mat DrawZoneMatrix(const std::filesystem::path& matrix_csv) {
  const CsvReader csv(matrix_csv);
  const std::vector<std::string>& header = csv.header();
  if (header.size() < 2 || header.front() != "truth" || header.back() != "no decision")
    ThrowAt(csv.path(), 1, header.empty() ? "truth" : header.front(),
            "not a zone confusion matrix (expected the header truth,<zone>...,no decision)");
  const size_t cols = header.size() - 1;
  std::vector<std::vector<long>> counts(csv.rows(), std::vector<long>(cols));
  for (size_t r = 0; r < csv.rows(); ++r)
    for (size_t c = 0; c < cols; ++c) {
      counts[r][c] = csv.Integer(r, c + 1);
      if (counts[r][c] < 0) csv.Fail(r, c + 1, "a count must be >= 0");
    }
  const int label_w = 170, cell_w = 100, cell_h = 36, top = 70;
  cv::Mat image(top + cell_h * int(std::max<size_t>(1, csv.rows())) + 20, label_w + cell_w * int(cols) + 20, CV_8UC3,
                cv::Scalar(255, 255, 255));
  DrawText(image, "zones: truth (rows) against prediction (columns)", {10, 22}, 0.55);
  auto fit = [](const std::string& s, size_t n) { return s.size() <= n ? s : s.substr(0, n - 1) + "."; };
  for (size_t c = 0; c < cols; ++c)
    DrawText(image, fit(header[c + 1], 12), {label_w + int(c) * cell_w + 4, top - 10}, 0.45);
  for (size_t r = 0; r < csv.rows(); ++r) {
    const int y = top + int(r) * cell_h;
    DrawText(image, fit(csv.Field(r, 0), 20), {10, y + cell_h / 2 + 5}, 0.45);
    long total = 0;
    for (const long n : counts[r]) total += n;
    for (size_t c = 0; c < cols; ++c) {
      const double share = total > 0 ? double(counts[r][c]) / double(total) : 0.0;
      const bool diagonal = header[c + 1] == csv.Field(r, 0), undecided = c + 1 == cols;
      const cv::Scalar full = undecided ? cv::Scalar(120, 120, 120) : diagonal ? cv::Scalar(60, 170, 60) : cv::Scalar(60, 60, 210);
      const cv::Scalar colour = cv::Scalar(255, 255, 255) * (1 - share) + full * share;
      const cv::Rect cell(label_w + int(c) * cell_w, y, cell_w - 2, cell_h - 2);
      cv::rectangle(image, cell, colour, cv::FILLED);
      DrawText(image, std::to_string(counts[r][c]), {cell.x + 8, cell.y + cell_h / 2 + 5}, 0.5,
               share > 0.6 ? cv::Scalar(255, 255, 255) : cv::Scalar(30, 30, 30));
    }
  }
  return image;
}

}  // namespace slowmark
