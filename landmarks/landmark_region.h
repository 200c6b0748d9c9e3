// Where a landmark spec's region is in one frame, from that frame's anchor row: the meeting
// point of landmark_spec.h (box units) and wall_model.h (the tag's wall).
//
//   spec.geometry == "box"   LandmarkBox: the offset and size in anchor-box units (ICIAP §3.1)
//   spec.geometry == "wall"  the offset and size in tag sides on the tag's wall, placed from the
//                            tag's corners (FitWall + WallRegionBox); a tracker row, which has no
//                            corners, borrows the shape of the nearest detector row of the same
//                            anchor (its corners moved and scaled with the box). Without any
//                            corners, or when the fit fails, the box units are used.
// Both agree for a tag seen face on; they differ in oblique close views, where only the wall
// keeps the region on the landmark.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/camera.h"
#include "landmarks/landmark_spec.h"
#include "landmarks/wall_model.h"

namespace slowmark {

class AnchorCorners {
 public:
  explicit AnchorCorners(const std::vector<AnchorRow>& rows);
  // The row's corners, or those of the nearest (by frame id) row of the same anchor that has
  // corners, moved and scaled from that row's box to this row's; nothing when the anchor has
  // no row with corners.
  std::optional<std::array<Eigen::Vector2d, 4>> For(const AnchorRow& row, double panorama_width) const;

 private:
  std::map<int, std::vector<const AnchorRow*>> with_corners_;  // by anchor id, in frame order
};

// The tag's wall in this row's frame (nothing without corners or when the fit fails).
std::optional<TagWall> WallOf(const AnchorRow& row, const AnchorCorners& corners, const CameraModel& camera);

// The spec's box in the row's frame (see the table above). On a panorama x is in [0, width).
// Nothing when a wall region cannot be imaged in that frame.
std::optional<Box> LandmarkBoxInFrame(const LandmarkSpec& spec, const AnchorRow& row, const AnchorCorners& corners,
                                      const CameraModel& camera);

}  // namespace slowmark
