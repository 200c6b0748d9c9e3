// Crops that wrap across a panorama's seam.
#pragma once

#include <opencv2/core.hpp>

namespace slowmark {

// Pixels [x0, x0 + w) × [y0, y0 + h) of an image of any type: columns wrap (panorama) or are
// clamped to the border, rows are clamped.
cv::Mat CropWrapped(const cv::Mat& image, int x0, int y0, int w, int h, bool panorama);

}  // namespace slowmark
