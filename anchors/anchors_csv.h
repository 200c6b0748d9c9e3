// anchors.csv: the anchors of a recording, one row per (frame, anchor id) (docs/design.md §4).
//
// Header: frame,id,x,y,w,h,source,score
//   frame    a frame id of the recording's frames.csv
//   id       anchor id (AprilTag id)
//   x,y,w,h  anchor box in image pixels, top-left and size (> 0); on a panorama x is in
//            [0, width) and a box crossing the seam has x + w > width
//   source   "detector" (found by the anchor detector) or "tracker" (gap filled by the
//            OpenCV tracker, anchors/anchor_track.h)
//   score    detector rows: the detector's confidence (AprilTag decision margin);
//            tracker rows: the IoU in [0, 1] between the fill's last tracked box and the
//            detection that closes the gap (0 for a fill past the last detection)
//   corners  (optional column, written by slowmark since 2026-12-15) detector rows: the tag's four
//            outer corners in pixels, "x0 y0 x1 y1 x2 y2 x3 y3" (the detector's order; x unwrapped
//            like the box's, so a seam-crossing tag may have x >= width); empty for tracker
//            rows. Labels use them to place a landmark on the tag's wall (landmarks/wall_model.h).
//            Files with the 8-column header (no corners) are still read.
// Rows are in increasing (frame, id) order; (frame, id) is unique.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

// kOdometry: labels only (labels.csv), a landmark label carried through odometry
// (landmarks/odometry_fill.h); never in anchors.csv.
enum class AnchorSource { kDetector, kTracker, kOdometry };

std::string ToString(AnchorSource source);

struct AnchorRow {
  long frame = 0;
  int id = 0;
  Box box;  // pixels
  AnchorSource source = AnchorSource::kDetector;
  double score = 0;
  std::optional<std::array<Eigen::Vector2d, 4>> corners = std::nullopt;  // pixels; detector rows only
};

// Header + rows (boxes with 2 decimals, score with 3), sorted by (frame, id).
std::string AnchorsCsv(std::vector<AnchorRow> rows);
void WriteAnchors(const std::filesystem::path& file, const std::vector<AnchorRow>& rows);
// Throws Error naming file, line and field on any bad row (unknown source, w/h <= 0,
// duplicate or out-of-order (frame, id)).
std::vector<AnchorRow> ReadAnchors(const std::filesystem::path& file);

}  // namespace slowmark
