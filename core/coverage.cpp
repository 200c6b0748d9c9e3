#include "core/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/options.h"

namespace slowmark {
namespace {
void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour = cv::Scalar(30, 30, 30),
          int thickness = 1) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}
}  // namespace

void CoverageOptions::Check() const {
  CheckOption(radius_m > 0 && radius_m <= 100, "CoverageOptions", "radius_m", "must be in (0, 100] m", radius_m);
  CheckOption(cell_m >= 0.01 && cell_m <= radius_m, "CoverageOptions", "cell_m",
              "must be in [0.01 m, radius_m]", cell_m);
  CheckOption(min_share >= 0 && min_share <= 1, "CoverageOptions", "min_share", "must be in [0, 1]", min_share);
  CheckOption(min_area_m2 >= 0, "CoverageOptions", "min_area_m2", "must be >= 0 m^2", min_area_m2);
  CheckOption(max_areas >= 0 && max_areas <= 1000, "CoverageOptions", "max_areas", "must be 0..1000", max_areas);
}

CoverageGrid RasterizeCoverage(const Lawn& lawn, const std::vector<Eigen::Vector2d>& positions,
                               const CoverageOptions& o) {
  o.Check();
  CoverageGrid g;
  g.cell_m = o.cell_m;
  const Eigen::Vector2d lo = lawn.Min(), hi = lawn.Max();
  g.origin = {lo.x(), hi.y()};
  g.cols = std::max(1, int(std::ceil((hi.x() - lo.x()) / o.cell_m)));
  g.rows = std::max(1, int(std::ceil((hi.y() - lo.y()) / o.cell_m)));
  if (double(g.rows) * g.cols > 4e8)
    throw Error("coverage: the lawn spans " + std::to_string(g.cols) + " x " + std::to_string(g.rows) +
                " cells of " + std::to_string(o.cell_m) + " m; use a larger cell");
  g.cells.assign(size_t(g.rows) * size_t(g.cols), 0);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (lawn.Drivable(g.Centre(r, c))) g.cells[size_t(r) * size_t(g.cols) + size_t(c)] = 1;
  const double r2 = o.radius_m * o.radius_m;
  const int reach = int(std::ceil(o.radius_m / o.cell_m)) + 1;
  for (const Eigen::Vector2d& p : positions) {
    const int pc = int(std::floor((p.x() - g.origin.x()) / o.cell_m));
    const int pr = int(std::floor((g.origin.y() - p.y()) / o.cell_m));
    for (int r = std::max(0, pr - reach); r <= std::min(g.rows - 1, pr + reach); ++r)
      for (int c = std::max(0, pc - reach); c <= std::min(g.cols - 1, pc + reach); ++c) {
        unsigned char& cell = g.cells[size_t(r) * size_t(g.cols) + size_t(c)];
        if (cell == 1 && (g.Centre(r, c) - p).squaredNorm() <= r2) cell = 2;
      }
  }
  return g;
}

namespace {

std::string CompassName(const Eigen::Vector2d& p, const Lawn& lawn) {
  const Eigen::Vector2d lo = lawn.Min(), hi = lawn.Max();
  const Eigen::Vector2d rel = (p - (lo + hi) / 2).cwiseQuotient((hi - lo).cwiseMax(1e-9) / 2);  // -1..1
  const char* ns = rel.y() > 1.0 / 3 ? "north" : rel.y() < -1.0 / 3 ? "south" : "";
  const char* ew = rel.x() > 1.0 / 3 ? "east" : rel.x() < -1.0 / 3 ? "west" : "";
  if (!*ns && !*ew) return "centre";
  if (*ns && *ew) return std::string(ns) + "-" + ew;
  return ns[0] ? ns : ew;
}

// The centre of the cell labelled `label` (within its bounding box `box`, cells) nearest
// `target` (m, world): a point in the area, where its centroid may fall on an obstacle or on
// covered lawn.
Eigen::Vector2d NearestCellOf(const CoverageGrid& g, const cv::Mat& labels, int label, const cv::Rect& box,
                              const Eigen::Vector2d& target) {
  Eigen::Vector2d best = target;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int r = box.y; r < box.y + box.height; ++r)
    for (int c = box.x; c < box.x + box.width; ++c) {
      if (labels.at<int>(r, c) != label) continue;
      const Eigen::Vector2d p(g.origin.x() + (c + 0.5) * g.cell_m, g.origin.y() - (r + 0.5) * g.cell_m);
      const double d2 = (p - target).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = p;
      }
    }
  return best;
}

std::vector<UncoveredArea> UncoveredAreas(const CoverageGrid& g, const Lawn& lawn, const CoverageOptions& o) {
  cv::Mat mask(g.rows, g.cols, CV_8U);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) mask.at<uchar>(r, c) = g.cells[size_t(r) * size_t(g.cols) + size_t(c)] == 1 ? 255 : 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<UncoveredArea> out;
  const double cell_area = g.cell_m * g.cell_m;
  for (int i = 1; i < n; ++i) {
    UncoveredArea a;
    a.area_m2 = stats.at<int>(i, cv::CC_STAT_AREA) * cell_area;
    if (a.area_m2 < o.min_area_m2) continue;
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    a.centroid = {g.origin.x() + (centroids.at<double>(i, 0) + 0.5) * g.cell_m,
                  g.origin.y() - (centroids.at<double>(i, 1) + 0.5) * g.cell_m};
    a.min = {g.origin.x() + x * g.cell_m, g.origin.y() - (y + h) * g.cell_m};
    a.max = {g.origin.x() + (x + w) * g.cell_m, g.origin.y() - y * g.cell_m};
    a.inside = NearestCellOf(g, labels, i, cv::Rect(x, y, w, h), a.centroid);
    a.where = CompassName(a.centroid, lawn);
    out.push_back(a);
  }
  std::sort(out.begin(), out.end(), [](const UncoveredArea& a, const UncoveredArea& b) { return a.area_m2 > b.area_m2; });
  if (out.size() > size_t(o.max_areas)) out.resize(size_t(o.max_areas));
  return out;
}

}  // namespace

CoverageReport ComputeCoverage(const Lawn& lawn, const std::vector<Eigen::Vector2d>& positions, const CoverageOptions& o) {
  const CoverageGrid g = RasterizeCoverage(lawn, positions, o);
  CoverageReport rep;
  rep.options = o;
  rep.lawn_source = lawn.source;
  rep.positions = long(positions.size());
  long lawn_cells = 0, covered = 0;
  for (unsigned char c : g.cells) {
    lawn_cells += c > 0;
    covered += c == 2;
  }
  rep.lawn_m2 = double(lawn_cells) * o.cell_m * o.cell_m;
  rep.covered_m2 = double(covered) * o.cell_m * o.cell_m;
  rep.share = lawn_cells > 0 ? double(covered) / double(lawn_cells) : 0;
  rep.uncovered = UncoveredAreas(g, lawn, o);
  return rep;
}

std::string CoverageReport::BriefReport(const std::string& what) const {
  char line[512];
  std::snprintf(line, sizeof line, "%s covers %.0f %% of the lawn (%.1f of %.1f m2 within %.2f m of %ld positions; lawn: %s)\n",
                what.c_str(), 100 * share, covered_m2, lawn_m2, options.radius_m, positions, lawn_source.c_str());
  std::string out = line;
  if (!low()) return out;
  std::snprintf(line, sizeof line,
                "warning: %s covers less than %.0f %% of the lawn: estimates elsewhere are guesses near the positions "
                "it knows. Drive the mapping run through:\n",
                what.c_str(), 100 * options.min_share);
  out += line;
  for (size_t i = 0; i < uncovered.size(); ++i) {
    const UncoveredArea& a = uncovered[i];
    std::snprintf(line, sizeof line, "  %zu. the %s: %.1f m2 around (%.1f, %.1f) m, x %.1f..%.1f, y %.1f..%.1f\n", i + 1,
                  a.where.c_str(), a.area_m2, a.inside.x(), a.inside.y(), a.min.x(), a.max.x(), a.min.y(), a.max.y());
    out += line;
  }
  return out;
}

nlohmann::json CoverageReport::ToJson() const {
  nlohmann::json areas = nlohmann::json::array();
  for (const UncoveredArea& a : uncovered)
    areas.push_back({{"where", a.where}, {"area_m2", a.area_m2}, {"centroid_m", {a.centroid.x(), a.centroid.y()}},
                     {"inside_m", {a.inside.x(), a.inside.y()}},
                     {"box_m", {a.min.x(), a.min.y(), a.max.x(), a.max.y()}}});
  return {{"share", share}, {"lawn_m2", lawn_m2}, {"covered_m2", covered_m2}, {"radius_m", options.radius_m},
          {"cell_m", options.cell_m}, {"positions", positions}, {"lawn", lawn_source}, {"low", low()},
          {"min_share", options.min_share}, {"uncovered", areas}};
}

void WriteCoveragePng(const std::filesystem::path& file, const Lawn& lawn, const std::vector<Eigen::Vector2d>& positions,
                      const CoverageReport& report, const std::string& title) {
  CoverageOptions o = report.options;
  const CoverageGrid g = RasterizeCoverage(lawn, positions, o);
  const double ppm = std::clamp(800.0 / std::max(g.cols, g.rows) / g.cell_m, 10.0, 80.0);  // pixels per metre
  const int margin = 30, top = 50, legend = 30;
  const int w = int(g.cols * g.cell_m * ppm) + 2 * margin, h = int(g.rows * g.cell_m * ppm) + top + margin + legend;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(int(margin + (p.x() - g.origin.x()) * ppm), int(top + (g.origin.y() - p.y()) * ppm));
  };
  const cv::Scalar kCovered(120, 200, 120), kUncovered(80, 160, 250), kObstacle(200, 200, 200);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const unsigned char v = g.cells[size_t(r) * size_t(g.cols) + size_t(c)];
      const Eigen::Vector2d centre = g.Centre(r, c);
      const bool in_polygon = PointInPolygon(lawn.polygon, centre);
      if (!in_polygon) continue;
      const cv::Scalar colour = v == 2 ? kCovered : v == 1 ? kUncovered : kObstacle;
      const cv::Point a = px(centre - Eigen::Vector2d(g.cell_m / 2, -g.cell_m / 2));
      const cv::Point b = px(centre + Eigen::Vector2d(g.cell_m / 2, -g.cell_m / 2));
      cv::rectangle(img, a, b, colour, cv::FILLED);
    }
  std::vector<cv::Point> poly;
  for (const auto& p : lawn.polygon) poly.push_back(px(p));
  cv::polylines(img, poly, true, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  for (size_t i = 1; i < positions.size(); ++i)
    if ((positions[i] - positions[i - 1]).norm() < 1.0)
      cv::line(img, px(positions[i - 1]), px(positions[i]), cv::Scalar(90, 40, 20), 1, cv::LINE_AA);
  for (size_t i = 0; i < report.uncovered.size(); ++i) {
    const cv::Point c = px(report.uncovered[i].inside);
    cv::circle(img, c, 11, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::circle(img, c, 11, cv::Scalar(30, 30, 200), 2, cv::LINE_AA);
    Text(img, std::to_string(i + 1), c + cv::Point(-5, 5), 0.5, cv::Scalar(30, 30, 200), 2);
  }
  char head[256];
  std::snprintf(head, sizeof head, "%s: %.0f %% of the lawn within %.1f m", title.c_str(), 100 * report.share, o.radius_m);
  Text(img, head, {margin, 30}, 0.6);
  const int ly = h - 12;
  int lx = margin;
  for (const auto& [colour, label] : std::vector<std::pair<cv::Scalar, std::string>>{
           {kCovered, "covered"}, {kUncovered, "not covered (numbered: the largest areas)"}, {kObstacle, "obstacle"}}) {
    cv::rectangle(img, {lx, ly - 12}, {lx + 14, ly + 2}, colour, cv::FILLED);
    Text(img, label, {lx + 20, ly}, 0.45);
    int baseline = 0;
    lx += 20 + cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width + 24;
  }
  WriteImageAtomic(file, img);
}

}  // namespace slowmark
