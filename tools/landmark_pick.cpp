#include "tools/landmark_pick.h"

#include <algorithm>
#include <cstdlib>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace slowmark::cli {

long LargestAnchorFrame(const std::vector<AnchorRow>& anchors, int anchor) {
  const AnchorRow* best = nullptr;
  for (const AnchorRow& a : anchors)
    if (a.id == anchor && a.source == AnchorSource::kDetector && (!best || a.box.w * a.box.h > best->box.w * best->box.h))
      best = &a;
  if (!best) throw Error("--pick: anchors.csv has no detector row of anchor " + std::to_string(anchor));
  return best->frame;
}

Box PickBox(const Recording& rec, long frame, const Box& anchor_box, const std::string& fallback) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw Error("--pick needs a display (DISPLAY is not set). Draw the landmark's box in frame " + std::to_string(frame) +
                " yourself and run: " + fallback);
  size_t index = 0;
  while (index < rec.frames.size() && rec.frames[index].frame != frame) ++index;
  if (index == rec.frames.size()) throw Error("--pick: frame " + std::to_string(frame) + " is not in the recording");
  cv::Mat image = rec.LoadImage(index);
  // Shown at most 1600 x 900 (a large photo shrinks; the box is scaled back).
  const double scale = std::min({1.0, 1600.0 / image.cols, 900.0 / image.rows});
  if (scale < 1) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::rectangle(image, cv::Rect2d(anchor_box.x * scale, anchor_box.y * scale, anchor_box.w * scale, anchor_box.h * scale),
                cv::Scalar(0, 200, 255), 1);
  const std::string title = "slowmark: drag a box around the landmark, then Enter (c cancels)";
  cv::Rect roi;
  try {
    cv::namedWindow(title, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    roi = cv::selectROI(title, image, false, false);
    cv::destroyWindow(title);
  } catch (const cv::Exception& e) {
    throw Error("--pick could not open a window on display " + std::string(display) + " (" + e.msg +
                "). Draw the landmark's box in frame " + std::to_string(frame) + " yourself and run: " + fallback);
  }
  if (roi.width <= 0 || roi.height <= 0)
    throw Error("--pick: no box was drawn (cancelled); nothing was written");
  return {roi.x / scale, roi.y / scale, roi.width / scale, roi.height / scale};
}

}  // namespace slowmark::cli
