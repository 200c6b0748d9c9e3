#include "localize/plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/options.h"

namespace slowmark {

void FigureOptions::Check() const {
  CheckOption(width > margin_left + margin_right + 10, "FigureOptions", "width", "too small for the margins", width);
  CheckOption(height > margin_top + margin_bottom + 10, "FigureOptions", "height", "too small for the margins", height);
}

cv::Scalar SeriesColor(int i) {
  static const cv::Scalar colors[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                      {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                      {34, 189, 188}, {207, 190, 23}};
  return colors[((i % 10) + 10) % 10];
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = p;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(std::abs(t) < 1e-12 ? 0 : t);
  return ticks;
}

void DrawText(cv::Mat& image, const std::string& text, cv::Point at, double scale, const cv::Scalar& color, int thickness) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

Figure::Figure(const FigureOptions& o, double x0, double x1, double y0, double y1)
    : options_(o), x0_(x0), x1_(x1 > x0 ? x1 : x0 + 1), y0_(y0), y1_(y1 > y0 ? y1 : y0 + 1) {
  o.Check();
  area_ = cv::Rect(o.margin_left, o.margin_top, o.width - o.margin_left - o.margin_right,
                   o.height - o.margin_top - o.margin_bottom);
  image_ = cv::Mat(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
}

cv::Point2f Figure::ToPixel(double x, double y) const {
  return {float(area_.x + (x - x0_) / (x1_ - x0_) * area_.width),
          float(area_.y + area_.height - (y - y0_) / (y1_ - y0_) * area_.height)};
}

void Figure::Axes() {
  const cv::Scalar grid(225, 225, 225), ink(60, 60, 60);
  for (double t : NiceTicks(x0_, x1_)) {
    const int u = int(ToPixel(t, y0_).x);
    cv::line(image_, {u, area_.y}, {u, area_.y + area_.height}, grid, 1);
    const std::string s = FormatNumber(std::round(t * 1000) / 1000);
    DrawText(image_, s, {u - 4 * int(s.size()), area_.y + area_.height + 18}, 0.45, ink);
  }
  for (double t : NiceTicks(y0_, y1_)) {
    const int v = int(ToPixel(x0_, t).y);
    cv::line(image_, {area_.x, v}, {area_.x + area_.width, v}, grid, 1);
    const std::string s = FormatNumber(std::round(t * 1000) / 1000);
    DrawText(image_, s, {area_.x - 10 - 8 * int(s.size()), v + 5}, 0.45, ink);
  }
  cv::rectangle(image_, area_, ink, 1);
  DrawText(image_, options_.title, {area_.x, 26}, 0.65, ink, 2);
  DrawText(image_, options_.x_label, {area_.x + area_.width / 2 - 4 * int(options_.x_label.size()), options_.height - 12}, 0.5, ink);
  cv::Mat label(24, int(options_.y_label.size()) * 9 + 8, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawText(label, options_.y_label, {2, 17}, 0.5, ink);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::max(0, area_.y + area_.height / 2 - rotated.rows / 2);
  if (rotated.rows + top <= image_.rows && rotated.cols <= area_.x)
    rotated.copyTo(image_(cv::Rect(2, top, rotated.cols, rotated.rows)));
}

void Figure::Line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& color, int thickness,
                  const std::string& label) {
  std::vector<cv::Point> pts;
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) pts.push_back(ToPixel(xs[i], ys[i]));
  cv::Mat roi = image_(area_);
  for (auto& p : pts) p -= area_.tl();
  if (pts.size() > 1) cv::polylines(roi, pts, false, color, thickness, cv::LINE_AA);
  if (!label.empty()) legend_.push_back({label, color});
}

void Figure::Points(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& color, int radius,
                    const std::string& label) {
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) cv::circle(image_, ToPixel(xs[i], ys[i]), radius, color, -1, cv::LINE_AA);
  if (!label.empty()) legend_.push_back({label, color});
}

void Figure::ErrorBars(const std::vector<double>& xs, const std::vector<double>& lo, const std::vector<double>& hi,
                       const cv::Scalar& color) {
  for (size_t i = 0; i < xs.size() && i < lo.size() && i < hi.size(); ++i) {
    const cv::Point a = ToPixel(xs[i], lo[i]), b = ToPixel(xs[i], hi[i]);
    cv::line(image_, a, b, color, 1, cv::LINE_AA);
    cv::line(image_, a - cv::Point(4, 0), a + cv::Point(4, 0), color, 1);
    cv::line(image_, b - cv::Point(4, 0), b + cv::Point(4, 0), color, 1);
  }
}

void Figure::Legend(Corner corner) {
  // Sized to the longest label so nothing is clipped at the plot's right edge.
  int text_w = 0;
  for (const auto& entry : legend_) {
    int base = 0;
    text_w = std::max(text_w, cv::getTextSize(entry.first, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width);
  }
  const int box_w = text_w + 44;
  const int x = std::max(area_.x + 4, area_.x + area_.width - box_w - 6);
  int y = corner == Corner::kTopRight ? area_.y + 18 : area_.br().y - 20 * int(legend_.size()) + 8;
  for (const auto& [label, color] : legend_) {
    cv::rectangle(image_, cv::Rect(x - 6, y - 13, box_w, 20), cv::Scalar(255, 255, 255), -1);
    cv::line(image_, {x, y - 4}, {x + 22, y - 4}, color, 3, cv::LINE_AA);
    DrawText(image_, label, {x + 30, y}, 0.45);
    y += 20;
  }
}

}  // namespace slowmark
