// Previews of a simulated recording, for people to look at:
//   contact sheet  a column of evenly spaced panoramas, each labelled with frame, pose, zone
//   map            the top-down map (map.png) with lawn outline, zones, tags (red), landmark
//                  regions (blue), the trajectory (yellow, start green, end red)
// Both read only the recording folder (recording.json, frames.csv, images/, scene.json, map.png).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "core/recording.h"

namespace slowmark::sim {

struct PreviewOptions {
  int sheet_frames = 8;       // panoramas on the contact sheet (max 1000)
  int sheet_width = 1440;     // px, each panorama is scaled to this width (max 16384)
  void Check() const;
};

cv::Mat ContactSheet(const Recording& recording, const PreviewOptions& options);
cv::Mat TrajectoryMap(const Recording& recording);

// Writes <out>/contact_sheet.png and <out>/map.png (atomically); returns their paths.
std::vector<std::filesystem::path> WritePreview(const Recording& recording, const std::filesystem::path& out,
                                                const PreviewOptions& options);

}  // namespace slowmark::sim
