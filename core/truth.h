// truth.csv: exact per-frame boxes written by the simulator (docs/formats.md).
//
// Header: frame,kind,id,x,y,w,h,visible
//   kind     "tag" (an AprilTag anchor) or "landmark" (a landmark region of the scene)
//   id       tag id, or landmark id as the scene numbers them
//   x,y,w,h  box in image pixels, top-left and size; for a tag it spans the four outer
//            corners of the black border (what libapriltag reports); on a panorama a box
//            crossing the seam has x + w > width
//   visible  1 when the object faces the camera, is in the image and is not occluded
//            (at least half of its sample points are seen), else 0
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

struct TruthRow {
  long frame = 0;
  std::string kind;  // "tag" or "landmark"
  int id = 0;
  Box box;           // pixels
  bool visible = false;
};

// Header + rows, as written: boxes with 2 decimals (pixels), visible as 0/1.
std::string TruthCsv(const std::vector<TruthRow>& rows);
// Throws Error naming file, line and field on bad input.
// Rows must be in non-decreasing frame order, (frame, kind, id) unique, w and h >= 0.
std::vector<TruthRow> ReadTruth(const std::filesystem::path& file);
// As above, and sets (*lines)[i] to the 1-based line of row i (for callers' own checks).
std::vector<TruthRow> ReadTruth(const std::filesystem::path& file, std::vector<long>* lines);

}  // namespace slowmark
