// The tag's wall: where a landmark at a fixed offset from an AprilTag lies in the image, from
// the tag's four corners rather than its box (ICIAP 2022 §3.1 defines the landmark at a fixed
// 2D offset from the anchor; §5 notes that this holds when both lie on one plane).
//
// Why: a fixed offset in box units is an affine approximation of the wall's perspective. It
// holds for views at a distance but not for close oblique ones: on sim18 a 24 x 44 px tag beside
// the garden gate, seen along the fence, has the gate 124 px wide where box units put 62 px, and
// the labels of that run's gate agreed with the truth in 60 % of its frames
// (docs/results/HISTORY.md, 2026-12-15). Here the landmark is a rectangle on the tag's
// plane, in units of the tag's side, and is projected through the camera model.
//
// Model: the tag is a square on a vertical plane, upright (its top edge level). In the camera
// frame (x right, y down, z forward; the camera level, so y is vertical) its centre is at unit
// distance along the ray through the corners' centre, its side is `side` (in those units: the
// tag's angular size) and the wall runs along the horizontal unit vector `along` (image right
// to the tag's right). FitWall finds `along` and `side` from the four corners by least squares
// on the reprojection (1 angle + 1 scale: stable for small tags, where a full homography's
// perspective terms drown in sub-pixel corner noise).
//
// Region coordinates: (u, v) on the wall, in tag sides, from the tag's centre; u along
// `along` (right in the image), v down. A region is centre (u, v) and size (w, h) there.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "core/camera.h"
#include "core/geometry.h"

namespace slowmark {

struct TagWall {
  Eigen::Vector3d centre = Eigen::Vector3d::UnitZ();  // unit ray to the tag's centre, camera frame
  Eigen::Vector3d along = Eigen::Vector3d::UnitX();   // horizontal unit vector along the wall
  double side = 0;                                    // tag side at unit distance
  double rms_px = 0;                                  // reprojection error of the corners, px
};

// Corners in image pixels, any order (sorted here into top-left, top-right, bottom-right,
// bottom-left); on a panorama the corners may straddle the seam (x is unwrapped around the
// first corner). Returns nothing when the camera cannot unproject or the fit degenerates.
std::optional<TagWall> FitWall(const CameraModel& camera, const std::array<Eigen::Vector2d, 4>& corners);

// The image box of the wall region with centre (u, v) and size (w, h) tag sides: the
// bounding box of its projected outline (sampled, so curved edges of a panorama count).
// Nothing when part of the outline cannot be imaged (behind the camera or a pinhole's plane).
// On a panorama x is wrapped into [0, width) (x + w may exceed width).
std::optional<Box> WallRegionBox(const CameraModel& camera, const TagWall& wall, double u, double v, double w,
                                 double h);

// The inverse for a drawn box: the wall region whose left, right, top and bottom edges pass
// through the box's edge midpoints (rays through them meet the wall). Nothing when a ray
// misses the wall (parallel or behind). Returns {u, v, w, h}.
std::optional<std::array<double, 4>> WallRegionOfBox(const CameraModel& camera, const TagWall& wall, const Box& box);

}  // namespace slowmark
