#include "localize/report.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/options.h"
#include "localize/plot.h"

namespace slowmark {
namespace {

// Maps world metres to the pixels of a background image (the simulator's map.png) or of a
// blank canvas covering the trajectory.
struct MapCanvas {
  cv::Mat image;
  double min_x = 0, max_y = 0, mpp = 0.05;
  cv::Point2f ToPixel(double x, double y) const { return {float((x - min_x) / mpp), float((max_y - y) / mpp)}; }
};

MapCanvas LoadCanvas(const Recording& rec) {
  MapCanvas c;
  const auto scene = rec.dir / "scene.json", map = rec.dir / "map.png";
  if (std::filesystem::exists(scene) && std::filesystem::exists(map)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(ReadFile(scene));
      c.min_x = j.at("map").at("min_x").get<double>();
      c.max_y = j.at("map").at("max_y").get<double>();
      c.mpp = j.at("map").at("metres_per_pixel").get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(scene.string() + ": field 'map': " + e.what());
    }
    c.image = cv::imread(map.string(), cv::IMREAD_COLOR);
    if (c.image.empty()) throw Error(map.string() + ": unreadable image");
    if (c.image.cols < 800) {
      cv::resize(c.image, c.image, cv::Size(), 2, 2, cv::INTER_CUBIC);
      c.mpp /= 2;
    }
    c.image = 0.6 * c.image + 0.4 * cv::Scalar(255, 255, 255);  // lighter, so marks stand out
    return c;
  }
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (const FrameRecord& f : rec.frames)
    if (f.truth) {
      x0 = std::min(x0, f.truth->x); x1 = std::max(x1, f.truth->x);
      y0 = std::min(y0, f.truth->y); y1 = std::max(y1, f.truth->y);
    }
  if (x0 > x1) { x0 = y0 = 0; x1 = y1 = 1; }
  c.mpp = std::max(x1 - x0, y1 - y0) / 700.0 + 1e-9;
  c.min_x = x0 - 50 * c.mpp;
  c.max_y = y1 + 50 * c.mpp;
  c.image = cv::Mat(int((y1 - y0) / c.mpp) + 100, int((x1 - x0) / c.mpp) + 100, CV_8UC3, cv::Scalar(250, 250, 250));
  return c;
}

std::map<long, Pose2> TruthByFrame(const Recording& rec) {
  std::map<long, Pose2> t;
  for (const FrameRecord& f : rec.frames)
    if (f.truth) t[f.frame] = *f.truth;
  return t;
}

cv::Mat TrajectoryPlot(const Recording& rec, const std::vector<Estimate>& estimates) {
  MapCanvas c = LoadCanvas(rec);
  const auto truth = TruthByFrame(rec);
  std::vector<cv::Point> path;
  for (const auto& [frame, p] : truth) path.push_back(c.ToPixel(p.x, p.y));
  const bool grid_like = path.size() > 1 && cv::norm(path[1] - path[0]) > 6;
  if (!grid_like) cv::polylines(c.image, path, false, cv::Scalar(90, 90, 90), 2, cv::LINE_AA);
  for (const Estimate& e : estimates) {
    if (e.estimator != "fused") continue;
    const auto t = truth.find(e.frame);
    if (t == truth.end()) continue;
    const cv::Point a = c.ToPixel(t->second.x, t->second.y), b = c.ToPixel(e.x, e.y);
    cv::line(c.image, a, b, cv::Scalar(120, 120, 255), 1, cv::LINE_AA);
  }
  for (const cv::Point& p : path) cv::circle(c.image, p, 2, cv::Scalar(60, 60, 60), -1, cv::LINE_AA);
  for (const Estimate& e : estimates) {
    if (e.estimator != "fused") continue;
    if (e.low_confidence)
      cv::circle(c.image, c.ToPixel(e.x, e.y), 3, cv::Scalar(0, 150, 255), 1, cv::LINE_AA);
    else
      cv::circle(c.image, c.ToPixel(e.x, e.y), 2, cv::Scalar(20, 20, 220), -1, cv::LINE_AA);
  }
  std::vector<cv::Point> filtered;  // the temporal filter's path, frame by frame
  for (const Estimate& e : estimates)
    if (e.estimator == "filtered") filtered.push_back(c.ToPixel(e.x, e.y));
  if (!filtered.empty()) cv::polylines(c.image, filtered, false, cv::Scalar(200, 110, 20), 2, cv::LINE_AA);
  // The key, on two lines so that it fits the image's width.
  DrawText(c.image, "truth (grey), fused estimate (red; orange rings: low-confidence),", {10, c.image.rows - 34}, 0.55,
           cv::Scalar(20, 20, 20), 2);
  DrawText(c.image, std::string("error (pink line)") + (filtered.empty() ? "" : ", filtered (blue line)"),
           {10, c.image.rows - 12}, 0.55, cv::Scalar(20, 20, 20), 2);
  const int bar = int(5.0 / c.mpp);
  cv::line(c.image, {10, 20}, {10 + bar, 20}, cv::Scalar(20, 20, 20), 3);
  DrawText(c.image, "5 m", {14 + bar, 26}, 0.55, cv::Scalar(20, 20, 20), 2);
  return c.image;
}

cv::Mat CdfPlot(const Metrics& metrics) {
  double max_err = 0.5;
  for (const EstimatorMetrics& m : metrics.estimators) max_err = std::max(max_err, m.p90 * 1.5);
  FigureOptions fo;
  fo.title = "Error CDF";
  fo.x_label = "Euclidean error (m)";
  fo.y_label = "share of estimates";
  Figure fig(fo, 0, max_err, 0, 1);
  fig.Axes();
  int i = 0;
  for (const EstimatorMetrics& m : metrics.estimators) {
    std::vector<double> e = m.errors, xs, ys;
    std::sort(e.begin(), e.end());
    for (size_t k = 0; k < e.size(); ++k) {
      xs.push_back(std::min(e[k], max_err));
      ys.push_back(double(k + 1) / e.size());
    }
    fig.Line(xs, ys, SeriesColor(i++), m.estimator == "fused" ? 3 : 2,
             m.estimator + " (median " + FormatFixed(m.median, 2) + " m)");
    if (m.estimator != "fused" || m.confident_frames == m.frames || m.confident_frames == 0) continue;
    std::vector<double> c;  // fused without its low-confidence rows: the share of all fused rows
    for (size_t k = 0; k < m.errors.size(); ++k)
      if (!m.low_confidence[k]) c.push_back(m.errors[k]);
    std::sort(c.begin(), c.end());
    xs.clear();
    ys.clear();
    for (size_t k = 0; k < c.size(); ++k) {
      xs.push_back(std::min(c[k], max_err));
      ys.push_back(double(k + 1) / c.size());
    }
    fig.Line(xs, ys, cv::Scalar(40, 40, 40), 1,
             "fused without low-confidence rows (" + std::to_string(m.confident_frames) + " of " +
                 std::to_string(m.frames) + ", median " + FormatFixed(m.confident_median, 2) + " m)");
  }
  fig.Legend(Figure::Corner::kBottomRight);  // CDFs rise on the left and run along the top
  return fig.image();
}

cv::Mat HeatmapPlot(const Recording& rec, const Metrics& metrics, double cell) {
  MapCanvas c = LoadCanvas(rec);
  const EstimatorMetrics* fused = metrics.Find("fused");
  if (!fused) return c.image;
  const auto truth = TruthByFrame(rec);
  std::map<std::pair<int, int>, std::vector<double>> cells;
  for (size_t i = 0; i < fused->errors.size(); ++i) {
    const Pose2& p = truth.at(fused->error_frames[i]);
    cells[{int(std::floor(p.x / cell)), int(std::floor(p.y / cell))}].push_back(fused->errors[i]);
  }
  const double top = std::max(0.1, fused->p90 * 1.5);
  cv::Mat overlay = c.image.clone();
  for (const auto& [key, errs] : cells) {
    const double med = Percentile(errs, 0.5);
    cv::Mat v(1, 1, CV_8U, cv::Scalar(int(std::min(1.0, med / top) * 255)));
    cv::Mat col;
    cv::applyColorMap(v, col, cv::COLORMAP_VIRIDIS);
    const cv::Point a = c.ToPixel(key.first * cell, (key.second + 1) * cell), b = c.ToPixel((key.first + 1) * cell, key.second * cell);
    cv::rectangle(overlay, a, b, cv::Scalar(col.at<cv::Vec3b>(0, 0)), -1);
  }
  cv::addWeighted(overlay, 0.75, c.image, 0.25, 0, c.image);
  // Colour bar.
  for (int i = 0; i < 200; ++i) {
    cv::Mat v(1, 1, CV_8U, cv::Scalar(int(i * 255 / 199))), col;
    cv::applyColorMap(v, col, cv::COLORMAP_VIRIDIS);
    cv::line(c.image, {20 + i, 30}, {20 + i, 45}, cv::Scalar(col.at<cv::Vec3b>(0, 0)), 1);
  }
  DrawText(c.image, "0 m", {14, 62}, 0.5, cv::Scalar(20, 20, 20), 2);
  DrawText(c.image, FormatFixed(top, 1) + " m", {195, 62}, 0.5, cv::Scalar(20, 20, 20), 2);
  DrawText(c.image, "median fused error per " + FormatFixed(cell, 1) + " m cell", {20, 22}, 0.5, cv::Scalar(20, 20, 20), 2);
  return c.image;
}

cv::Mat ScalingPlot(const std::filesystem::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
  std::vector<double> n, med, lo, hi, coverage;
  try {
    for (const auto& p : j.at("points")) {
      n.push_back(p.at("landmarks").get<double>());
      med.push_back(p.at("median_m").get<double>());
      lo.push_back(p.at("p25_m").get<double>());
      hi.push_back(p.at("p75_m").get<double>());
      coverage.push_back(p.contains("coverage") ? p.at("coverage").get<double>() : -1);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": field 'points': " + e.what());
  }
  double top = 0.1;
  for (double h : hi) top = std::max(top, h * 1.15);
  FigureOptions fo;
  fo.title = "Median error against the number of landmarks";
  fo.x_label = "landmarks";
  fo.y_label = "median error (m)";
  Figure fig(fo, 0.5, n.empty() ? 10.5 : n.back() + 0.5, 0, top);
  fig.Axes();
  fig.ErrorBars(n, lo, hi, SeriesColor(0));
  fig.Line(n, med, SeriesColor(0), 2, "median over permutations (bars: 25-75 %)");
  fig.Points(n, med, SeriesColor(0), 4);
  bool labelled = false;
  for (size_t i = 0; i < n.size(); ++i) {
    if (coverage[i] < 0) continue;
    const cv::Point2f at = fig.ToPixel(n[i], hi[i]);
    DrawText(fig.image(), FormatFixed(100 * coverage[i], 0) + " %", {int(at.x) - 14, int(at.y) - 8}, 0.45,
             cv::Scalar(90, 90, 90));
    labelled = true;
  }
  if (labelled)
    DrawText(fig.image(), "labels: share of frames with an estimate", {fig.plot_area().x + 10, fig.plot_area().br().y - 12},
             0.45, cv::Scalar(90, 90, 90));
  fig.Legend();
  return fig.image();
}
}  // namespace

void ReportOptions::Check() const {
  CheckOption(heatmap_cell > 0, "ReportOptions", "heatmap_cell", "must be > 0 m", heatmap_cell);
}

std::vector<std::filesystem::path> WriteReport(const Recording& rec, const std::vector<Estimate>& estimates,
                                               const std::filesystem::path& out, const ReportOptions& options) {
  options.Check();
  const Metrics metrics = Evaluate(rec, estimates);
  std::vector<std::filesystem::path> files;
  auto write = [&](const std::string& name, const cv::Mat& image) {
    WriteImageAtomic(out / name, image);
    files.push_back(out / name);
  };
  write("trajectory.png", TrajectoryPlot(rec, estimates));
  write("error_cdf.png", CdfPlot(metrics));
  write("error_heatmap.png", HeatmapPlot(rec, metrics, options.heatmap_cell));
  const bool scaling = !options.scaling_json.empty();
  if (scaling) write("scaling.png", ScalingPlot(options.scaling_json));
  std::string md = "# slowmark localization report\n\nRecording `" + rec.dir.string() + "`, " +
                   std::to_string(rec.frames.size()) + " frames.\n\n" + MetricsMarkdown(metrics) +
                   "\n## Trajectory\n\n![trajectory](trajectory.png)\n\n## Error CDF\n\n![error CDF](error_cdf.png)\n\n"
                   "## Where the errors are\n\n![error heatmap](error_heatmap.png)\n";
  if (scaling) md += "\n## Scaling with the number of landmarks\n\n![scaling](scaling.png)\n";
  WriteFileAtomic(out / "report.md", md);
  files.push_back(out / "report.md");
  WriteFileAtomic(out / "metrics.json", MetricsJson(metrics).dump(2) + "\n");
  files.push_back(out / "metrics.json");
  return files;
}

}  // namespace slowmark
