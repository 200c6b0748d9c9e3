// Landmark specs and landmarks.json (ICIAP 2022 §3.1; docs/design.md §5 landmarks).
//
// A landmark is a region at a fixed 2D offset from an anchor, set once: its box in a frame is
// the anchor's box in that frame moved and scaled in anchor-box units,
//   centre = anchor centre + (offset_x · anchor w, offset_y · anchor h)
//   size   = (width · anchor w, height · anchor h)
// (x right, y down, pixels). When anchor and landmark lie on one plane (a tag on a wall next
// to a window), this stays on the same part of the scene as the robot moves (§5 of the paper).
// On a panorama the box's x is wrapped into [0, image width).
//
// landmarks.json (format version 1):
//   {"format": "slowmark-landmarks", "format_version": 1,
//    "landmarks": [{"id": 0, "name": "shed window", "anchor": 0,
//                   "offset": [-1.9, -0.1], "size": [2.6, 1.4],
//                   "mode": "box", "defined": {...how it was set...}}, ...]}
//   optional "geometry": "box" (default) | "wall" (offset and size in tag sides on the tag's
//   wall, landmarks/landmark_region.h);
//   id unique, an integer in 0..2^31-1; anchor an integer >= 0 (integers are read exactly:
//   0.5 or 2^32 are refused, never truncated); offset within +-1000 and size in (0, 1000]
//   anchor-box units (core/limits.h kMaxAnchorUnits); mode one of box | offset | random | auto;
//   "defined" is free form provenance (frame, drawn box, offset name, seed, auto score).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

inline constexpr int kLandmarksFormatVersion = 1;

struct LandmarkSpec {
  int id = 0;                // landmark id, unique in a landmarks.json
  std::string name;          // free text
  int anchor = 0;            // anchor id (AprilTag id)
  double offset_x = 0;       // centre offset, anchor widths (right positive)
  double offset_y = 0;       // centre offset, anchor heights (down positive)
  double width = 1;          // anchor widths
  double height = 1;         // anchor heights
  std::string mode = "box";  // box | offset | random | auto
  // How offset and size are measured (landmarks/landmark_region.h): "box" = anchor-box units;
  // "wall" = tag sides on the tag's wall, placed from the tag's corners.
  std::string geometry = "box";
  nlohmann::json defined = nlohmann::json::object();  // provenance
};

// The landmark's box for an anchor box. panorama_width > 0 wraps x into [0, width).
Box LandmarkBox(const LandmarkSpec& spec, const Box& anchor_box, double panorama_width);
// The spec (offset and size) that turns anchor_box into landmark_box; on a panorama the
// landmark box's x is taken on the cylinder closest to the anchor.
LandmarkSpec SpecFromBoxes(const Box& anchor_box, const Box& landmark_box, double panorama_width);
// Throws UsageError unless |offset| <= kMaxAnchorUnits and 0 < size <= kMaxAnchorUnits
// (core/limits.h; the range ReadLandmarks accepts), so that no writer emits what the reader
// refuses.
void CheckSpecRange(const LandmarkSpec& spec);
// Whether a box lies inside the image: vertically always; horizontally only when the image
// is not a panorama (a panorama box may cross the seam).
bool BoxInImage(const Box& box, int width, int height, bool panorama);

nlohmann::json ToJson(const std::vector<LandmarkSpec>& specs);
std::string LandmarksJson(const std::vector<LandmarkSpec>& specs);
void WriteLandmarks(const std::filesystem::path& file, const std::vector<LandmarkSpec>& specs);
// Throws Error naming the file, the line of the offending key and the field.
std::vector<LandmarkSpec> ReadLandmarks(const std::filesystem::path& file);

}  // namespace slowmark
