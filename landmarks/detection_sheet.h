// A picture of what the landmark detector found, for people to look at (issue 4): a column of
// evenly spaced frames of a recording with each landmark's detection drawn in its colour and
// labelled "<id> <score>", and, where the recording has truth.csv, the visible truth landmark
// boxes in thin white. Boxes that cross the 360° seam of a panorama are drawn on both sides.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/recording.h"
#include "core/truth.h"
#include "landmarks/detections.h"

namespace slowmark {

struct DetectionSheetOptions {
  int frames = 8;          // frames on the sheet, evenly spaced over the recording (max 1000)
  int max_width = 1440;    // frames wider than this are scaled down, px (max 16384)
  void Check() const;
};

// `truth` may be empty. Throws Error when a frame's image cannot be read.
cv::Mat DetectionSheet(const Recording& recording, const std::vector<DetectionRow>& detections,
                       const std::vector<TruthRow>& truth, const DetectionSheetOptions& options = {});

}  // namespace slowmark
