#include "tools/simgarden/preview.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/options.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::sim {
namespace {

nlohmann::json ReadSceneJson(const Recording& rec) {
  const std::filesystem::path file = rec.dir / "scene.json";
  try {
    return nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
}

void Label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.5) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

std::vector<cv::Point> PolygonPixels(const nlohmann::json& poly, const MapGeometry& g, bool xyz = false) {
  std::vector<cv::Point> pts;
  for (const auto& p : poly) {
    (void)xyz;
    const cv::Point2f q = g.ToPixel(p[0].get<double>(), p[1].get<double>());
    pts.push_back(cv::Point(int(std::lround(q.x)), int(std::lround(q.y))));
  }
  return pts;
}
}  // namespace

void PreviewOptions::Check() const {
  CheckOption(sheet_frames >= 1 && sheet_frames <= 1000, "PreviewOptions", "sheet_frames",
              "must be 1..1000", sheet_frames);
  CheckOption(sheet_width >= 64 && sheet_width <= 16384, "PreviewOptions", "sheet_width",
              "must be 64..16384 px", sheet_width);
}

cv::Mat ContactSheet(const Recording& rec, const PreviewOptions& o) {
  o.Check();
  if (rec.frames.empty()) throw Error(rec.dir.string() + ": recording has no frames");
  const int n = std::min<int>(o.sheet_frames, int(rec.frames.size()));
  std::vector<cv::Mat> rows;
  for (int i = 0; i < n; ++i) {
    const size_t k = n == 1 ? 0 : size_t(double(i) * (rec.frames.size() - 1) / (n - 1));
    cv::Mat img = rec.LoadImage(k), scaled;
    const double s = double(o.sheet_width) / img.cols;
    cv::resize(img, scaled, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const FrameRecord& f = rec.frames[k];
    char text[200];
    if (f.truth) {
      std::snprintf(text, sizeof(text), "frame %ld  t=%.1fs  x=%.2f y=%.2f yaw=%.0fdeg  %s", f.frame, f.t,
                    f.truth->x, f.truth->y, f.truth->yaw * 180 / kPi, f.zone.c_str());
    } else {
      std::snprintf(text, sizeof(text), "frame %ld  t=%.1fs", f.frame, f.t);
    }
    Label(scaled, text, cv::Point(8, 18));
    rows.push_back(scaled);
    rows.push_back(cv::Mat(4, scaled.cols, scaled.type(), cv::Scalar(255, 255, 255)));
  }
  rows.pop_back();
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  return sheet;
}

cv::Mat TrajectoryMap(const Recording& rec) {
  const nlohmann::json scene = ReadSceneJson(rec);
  MapGeometry g;
  try {
    g.min_x = scene.at("map").at("min_x").get<double>();
    g.max_y = scene.at("map").at("max_y").get<double>();
    g.metres_per_pixel = scene.at("map").at("metres_per_pixel").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error((rec.dir / "scene.json").string() + ": field 'map': " + e.what());
  }
  const std::filesystem::path map_file = rec.dir / "map.png";
  cv::Mat map = cv::imread(map_file.string(), cv::IMREAD_COLOR);
  if (map.empty()) throw Error(map_file.string() + ": missing or unreadable image");
  // Small gardens are drawn at 2.5 cm per pixel so labels stay readable.
  if (map.cols < 800) {
    cv::resize(map, map, cv::Size(), 2, 2, cv::INTER_CUBIC);
    g.metres_per_pixel /= 2;
  }
  cv::Mat overlay = map.clone();
  if (scene.contains("zones"))
    for (const auto& z : scene["zones"]) {
      const auto pts = PolygonPixels(z["polygon"], g);
      cv::polylines(overlay, pts, true, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      cv::Point c(0, 0);
      for (const auto& p : pts) c += p;
      c = c / double(pts.size());
      Label(overlay, z["name"].get<std::string>(), c + cv::Point(-30, 0), 0.45);
    }
  cv::polylines(overlay, PolygonPixels(scene["lawn"], g), true, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
  std::vector<cv::Point> path;
  for (const FrameRecord& f : rec.frames)
    if (f.truth) {
      const cv::Point2f q = g.ToPixel(f.truth->x, f.truth->y);
      path.push_back(cv::Point(int(std::lround(q.x)), int(std::lround(q.y))));
    }
  if (path.size() > 1) cv::polylines(overlay, path, false, cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
  for (const cv::Point& p : path)
    if (path.size() < 3000) cv::circle(overlay, p, 1, cv::Scalar(0, 200, 255), -1);
  if (!path.empty()) {
    cv::circle(overlay, path.front(), 6, cv::Scalar(0, 200, 0), -1, cv::LINE_AA);
    cv::circle(overlay, path.back(), 6, cv::Scalar(0, 0, 230), -1, cv::LINE_AA);
  }
  auto draw_quads = [&](const char* key, const cv::Scalar& color, const char* prefix, int label_dy) {
    if (!scene.contains(key)) return;
    for (const auto& item : scene[key]) {
      const auto pts = PolygonPixels(item["corners"], g);
      cv::line(overlay, pts[0], pts[1], color, 4, cv::LINE_AA);
      const auto& n = item["normal"];
      const cv::Point mid = (pts[0] + pts[1]) / 2;
      const cv::Point tip = mid + cv::Point(int(n[0].get<double>() * 12), int(-n[1].get<double>() * 12));
      cv::arrowedLine(overlay, mid, tip, color, 2, cv::LINE_AA);
      Label(overlay, std::string(prefix) + std::to_string(item["id"].get<int>()), tip + cv::Point(4, label_dy), 0.45);
    }
  };
  draw_quads("tags", cv::Scalar(40, 40, 255), "tag ", -4);
  draw_quads("landmarks", cv::Scalar(255, 120, 40), "landmark ", 14);
  // Scale bar: 5 m.
  const int bar = int(5.0 / g.metres_per_pixel);
  cv::line(overlay, cv::Point(12, overlay.rows - 14), cv::Point(12 + bar, overlay.rows - 14), cv::Scalar(255, 255, 255), 3);
  Label(overlay, "5 m", cv::Point(16 + bar, overlay.rows - 9), 0.5);
  Label(overlay, "N ^", cv::Point(overlay.cols - 40, 20), 0.5);
  return overlay;
}

std::vector<std::filesystem::path> WritePreview(const Recording& rec, const std::filesystem::path& out,
                                                const PreviewOptions& o) {
  const std::filesystem::path sheet = out / "contact_sheet.png", map = out / "map.png";
  WriteImageAtomic(sheet, ContactSheet(rec, o));
  WriteImageAtomic(map, TrajectoryMap(rec));
  return {sheet, map};
}

}  // namespace slowmark::sim
