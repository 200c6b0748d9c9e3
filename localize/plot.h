// A small plotting canvas on OpenCV for the report's PNGs (no plotting library needed).
//
// A Figure maps data coordinates to a plot area with margins, draws axes with ticks at
// "nice" steps, a title, axis labels, polylines, points and a legend. Colours are BGR.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace slowmark {

struct FigureOptions {
  int width = 900, height = 600;  // px
  int margin_left = 70, margin_right = 20, margin_top = 40, margin_bottom = 55;  // px
  std::string title, x_label, y_label;
  void Check() const;
};

class Figure {
 public:
  Figure(const FigureOptions& options, double x0, double x1, double y0, double y1);
  cv::Point2f ToPixel(double x, double y) const;
  void Axes();  // frame, ticks, labels, title
  void Line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& color, int thickness = 2,
            const std::string& label = "");
  void Points(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& color, int radius = 2,
              const std::string& label = "");
  // Vertical error bars (e.g. spread over permutations).
  void ErrorBars(const std::vector<double>& xs, const std::vector<double>& lo, const std::vector<double>& hi,
                 const cv::Scalar& color);
  // The legend in a corner of the plot area, where the curves leave room (an error CDF: the
  // bottom right; a curve falling from the left: the top right).
  enum class Corner { kTopRight, kBottomRight };
  void Legend(Corner corner = Corner::kTopRight);
  cv::Mat& image() { return image_; }
  cv::Rect plot_area() const { return area_; }

 private:
  FigureOptions options_;
  double x0_, x1_, y0_, y1_;
  cv::Rect area_;
  cv::Mat image_;
  std::vector<std::pair<std::string, cv::Scalar>> legend_;
};

// Distinct series colours (BGR), cycling.
cv::Scalar SeriesColor(int index);
// Ticks at 1, 2 or 5 times a power of ten covering [lo, hi] with about `target` steps.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
void DrawText(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.5,
              const cv::Scalar& color = cv::Scalar(30, 30, 30), int thickness = 1);

}  // namespace slowmark
