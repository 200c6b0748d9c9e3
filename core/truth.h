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

std::string TruthCsv(const std::vector<TruthRow>& rows);  // header + rows, as written
// Throws Error naming file, line and field on bad input.
std::vector<TruthRow> ReadTruth(const std::filesystem::path& file);

}  // namespace slowmark
