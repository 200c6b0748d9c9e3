#include "landmarks/landmark_region.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace slowmark {

AnchorCorners::AnchorCorners(const std::vector<AnchorRow>& rows) {
  for (const AnchorRow& r : rows)
    if (r.corners) with_corners_[r.id].push_back(&r);
  for (auto& [id, v] : with_corners_)
    std::stable_sort(v.begin(), v.end(), [](const AnchorRow* a, const AnchorRow* b) { return a->frame < b->frame; });
}

std::optional<std::array<Eigen::Vector2d, 4>> AnchorCorners::For(const AnchorRow& row, double panorama_width) const {
  if (row.corners) return row.corners;
  const auto it = with_corners_.find(row.id);
  if (it == with_corners_.end()) return std::nullopt;
  const std::vector<const AnchorRow*>& v = it->second;
  auto next = std::lower_bound(v.begin(), v.end(), row.frame, [](const AnchorRow* a, long f) { return a->frame < f; });
  const AnchorRow* nearest = next == v.end() ? v.back() : *next;
  if (next != v.begin() && (next == v.end() || row.frame - (*(next - 1))->frame < (*next)->frame - row.frame))
    nearest = *(next - 1);
  // Corners relative to the nearest row's box, in box units, placed in this row's box.
  std::array<Eigen::Vector2d, 4> out = *nearest->corners;
  for (Eigen::Vector2d& c : out) {
    double dx = c.x() - nearest->box.x;
    if (panorama_width > 0) dx -= panorama_width * std::round((dx - 0.5 * nearest->box.w) / panorama_width);
    c = {row.box.x + dx / nearest->box.w * row.box.w, row.box.y + (c.y() - nearest->box.y) / nearest->box.h * row.box.h};
  }
  return out;
}

std::optional<TagWall> WallOf(const AnchorRow& row, const AnchorCorners& corners, const CameraModel& camera) {
  const double width = camera.type == CameraModelType::kPanorama ? camera.width : 0.0;
  const auto c = corners.For(row, width);
  if (!c) return std::nullopt;
  return FitWall(camera, *c);
}

std::optional<Box> LandmarkBoxInFrame(const LandmarkSpec& spec, const AnchorRow& row, const AnchorCorners& corners,
                                      const CameraModel& camera) {
  const bool panorama = camera.type == CameraModelType::kPanorama;
  if (spec.geometry == "wall") {
    if (const auto wall = WallOf(row, corners, camera))
      return WallRegionBox(camera, *wall, spec.offset_x, spec.offset_y, spec.width, spec.height);
  }
  return LandmarkBox(spec, row.box, panorama ? camera.width : 0.0);
}

}  // namespace slowmark
