#include "landmarks/detection_sheet.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/options.h"

namespace slowmark {
namespace {

cv::Scalar LandmarkColour(int id) {
  static const cv::Scalar kColours[] = {{40, 40, 230}, {230, 120, 30}, {40, 200, 40}, {200, 40, 200},
                                        {30, 200, 230}, {230, 200, 40}, {120, 60, 180}, {60, 140, 255}};
  return kColours[size_t(std::abs(id)) % (sizeof(kColours) / sizeof(kColours[0]))];
}

// Draws `box` (frame pixels) scaled by `s`, and its copy one panorama width to the left or
// right when it crosses the seam.
void DrawBox(cv::Mat& image, const Box& box, double s, int frame_width, bool panorama, const cv::Scalar& colour,
             int thickness) {
  for (int shift : {0, -1, 1}) {
    if (shift != 0 && !panorama) continue;
    const double x = box.x + shift * frame_width;
    if (shift != 0 && (x + box.w <= 0 || x >= frame_width)) continue;
    cv::rectangle(image, cv::Rect(int(x * s), int(box.y * s), std::max(1, int(box.w * s)), std::max(1, int(box.h * s))),
                  colour, thickness);
  }
}

void Label(cv::Mat& image, const std::string& text, cv::Point at, const cv::Scalar& colour) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
}
}  // namespace

void DetectionSheetOptions::Check() const {
  CheckOption(frames >= 1 && frames <= 1000, "DetectionSheetOptions", "frames", "must be 1..1000", frames);
  CheckOption(max_width >= 64 && max_width <= 16384, "DetectionSheetOptions", "max_width",
              "must be 64..16384 px", max_width);
}

cv::Mat DetectionSheet(const Recording& recording, const std::vector<DetectionRow>& detections,
                       const std::vector<TruthRow>& truth, const DetectionSheetOptions& options) {
  options.Check();
  std::multimap<long, const DetectionRow*> by_frame;
  for (const DetectionRow& d : detections) by_frame.insert({d.frame, &d});
  std::multimap<long, const TruthRow*> truth_by_frame;
  for (const TruthRow& t : truth)
    if (t.kind == "landmark" && t.visible) truth_by_frame.insert({t.frame, &t});
  const bool panorama = recording.info.camera.type == CameraModelType::kPanorama;
  const size_t n = std::min(recording.frames.size(), size_t(options.frames));
  std::vector<cv::Mat> rows;
  for (size_t k = 0; k < n; ++k) {
    const size_t index = n == 1 ? 0 : k * (recording.frames.size() - 1) / (n - 1);
    cv::Mat image = recording.LoadImage(index);
    const int frame_width = image.cols;
    const double s = std::min(1.0, double(options.max_width) / image.cols);
    if (s < 1) cv::resize(image, image, cv::Size(), s, s, cv::INTER_AREA);
    const long frame = recording.frames[index].frame;
    for (auto [it, end] = truth_by_frame.equal_range(frame); it != end; ++it)
      DrawBox(image, it->second->box, s, frame_width, panorama, cv::Scalar(255, 255, 255), 1);
    int found = 0;
    for (auto [it, end] = by_frame.equal_range(frame); it != end; ++it, ++found) {
      const DetectionRow& d = *it->second;
      DrawBox(image, d.box, s, frame_width, panorama, LandmarkColour(d.landmark), 2);
      char text[48];
      std::snprintf(text, sizeof(text), "%d %.2f", d.landmark, d.score);
      Label(image, text, {int(d.box.x * s), std::max(12, int(d.box.y * s) - 3)}, LandmarkColour(d.landmark));
    }
    Label(image, "frame " + std::to_string(frame) + ": " + std::to_string(found) + " detections", {6, 16},
          cv::Scalar(255, 255, 255));
    rows.push_back(image);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  return sheet;
}

}  // namespace slowmark
