// Crops that wrap across a panorama's seam: the one crop of every layer (views, the detector's
// refinement and board hiding, landmark checks, odometry fill, the CLI's sheets).
//
// A panorama's columns repeat every image width, so a box that crosses the seam (x + w >
// width) or starts left of it (x < 0) is one contiguous crop. A pinhole image has no seam:
// there a column outside the image repeats the border column. Rows never wrap; a row outside
// the image repeats the border row. The result is a pure copy of pixels, of the image's type.
#pragma once

#include <opencv2/core.hpp>

namespace slowmark {

// Pixels [x0, x0 + w) × [y0, y0 + h) of an image of any type (w, h >= 1): columns wrap
// (panorama) or are clamped to the border, rows are clamped.
cv::Mat CropWrapped(const cv::Mat& image, int x0, int y0, int w, int h, bool panorama);

}  // namespace slowmark
