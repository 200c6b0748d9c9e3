#include "landmarks/window_search.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/image_crop.h"

namespace slowmark::detector {

Box WindowBox(const LandmarkModel& m, const Level& level, int r, int c, double pano_width) {
  Box b{c * level.cell_x, level.y0 + r * level.cell_y, m.cells_w * level.cell_x, m.cells_h * level.cell_y};
  if (pano_width > 0) b.x = WrapX(b.x, pano_width);
  return b;
}

std::pair<int, int> WindowRows(const LandmarkModel& m, const Level& level, const DetectorOptions& o, int image_rows) {
  const int rows = level.rows() - m.cells_h + 1;
  const double h = m.cells_h * level.cell_y;
  const auto [lo, hi] = CentreRange(m, h, o, image_rows);
  // centre(r) = y0 + (r·cell + cells_h·cell/2)·sy
  const double step = level.cell_y, off = level.y0 + 0.5 * h;
  const int r0 = std::max(0, int(std::ceil((lo - off) / step)));
  const int r1 = std::min(rows, int(std::floor((hi - off) / step)) + 1);
  return {r0, std::max(r0, r1)};
}

std::vector<float> Window(const LandmarkModel& m, const Level& level, int r, int c) {
  std::vector<float> x;
  x.reserve(size_t(m.cells_w) * m.cells_h * level.map.stride);
  for (int dy = 0; dy < m.cells_h; ++dy) x.insert(x.end(), level.At(r + dy, c), level.At(r + dy, c) + m.cells_w * level.map.stride);
  return x;
}

Best BestWindow(const LandmarkModel& m, const Pyramid& p, const DetectorOptions& o, double pano_width,
                int image_rows, const Box* exclude) {
  Best best;
  for (const Level& level : p.levels) {
    if (!ModelUsesScale(m, level.scale, o)) continue;
    Scan(m, level, pano_width > 0, o, image_rows, [&](int r, int c, float s) {
      if (s <= best.score) return;
      const Box b = WindowBox(m, level, r, c, pano_width);
      if (exclude && IoU(b, *exclude, pano_width) >= o.mining.negative_iou) return;
      best = {s, b, true, level.scale, level.stretch};
    });
  }
  return best;
}

Box Scaled(const Box& b, double fw, double fh, double pano_width) {
  if (fw == 1 && fh == 1) return b;
  Box out{b.CenterX() - 0.5 * fw * b.w, b.CenterY() - 0.5 * fh * b.h, fw * b.w, fh * b.h};
  if (pano_width > 0) out.x = WrapX(out.x, pano_width);
  return out;
}

Box WithContext(const LandmarkModel& m, const Box& b, double pano_width) {
  return Scaled(b, m.context_width, m.context, pano_width);
}
Box WithoutContext(const LandmarkModel& m, const Box& b, double pano_width) {
  return Scaled(b, 1 / m.context_width, 1 / m.context, pano_width);
}

}  // namespace slowmark::detector
