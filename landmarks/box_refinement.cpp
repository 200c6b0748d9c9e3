#include "landmarks/box_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/image_crop.h"
#include "landmarks/feature_pyramid.h"

namespace slowmark::detector {

// The refinement's stretch span (a factor each side of the level's stretch: one step of the
// default stretch grid; 3.2 let the box drift to wrong shapes on sim18, docs/results/landmarks.md)
// and how much finer than min_stretched_cell its cells may be (the crop is small, so the
// search can afford cells of half a pixel: far oblique views are 3-6 px wide).
constexpr double kRefineStretchSpan = 1.8;
constexpr double kRefineCellFactor = 0.5;

std::vector<double> RefineStretches(double stretch, int n, const DetectorOptions& o) {
  const double max_stretch = *std::max_element(o.pyramid.stretch.begin(), o.pyramid.stretch.end());
  std::vector<double> out;
  for (int i = -n; i <= n; ++i) {
    const double k = std::clamp(stretch * std::pow(kRefineStretchSpan, double(i) / n), 1.0, max_stretch);
    if (out.empty() || k > out.back() + 1e-6) out.push_back(k);
  }
  return out;
}

double ParabolaPeak(double lo, double mid, double hi) {
  const double d = lo - 2 * mid + hi;
  return d < 0 ? std::clamp(0.5 * (lo - hi) / d, -0.5, 0.5) : 0.0;
}

namespace {

// One refinement level's window scores (crop coordinates), kept for the sub-cell fit.
struct RefineScores {
  int j = 0;           // scale step, -n..n
  double stretch = 1;  // nominal stretch
  double cell_x = 1, cell_y = 1, y0 = 0;
  int rows = 0, cols = 0;  // windows
  std::vector<float> grid;
  float At(int r, int c) const { return grid[size_t(r) * size_t(cols) + size_t(c)]; }
  Box WindowAt(const LandmarkModel& m, int r, int c) const {
    return {c * cell_x, y0 + r * cell_y, m.cells_w * cell_x, m.cells_h * cell_y};
  }
};

// The best score at scale step j and nominal stretch k among windows meeting `ref` at IoU >=
// 0.5 (-inf when that level was not built).
double NeighbourBest(const LandmarkModel& m, const std::vector<RefineScores>& all, int j, double k, const Box& ref) {
  double v = -std::numeric_limits<double>::infinity();
  for (const RefineScores& sc : all) {
    if (sc.j != j || std::abs(sc.stretch - k) > 1e-9) continue;
    for (int r = 0; r < sc.rows; ++r)
      for (int c = 0; c < sc.cols; ++c)
        if (sc.At(r, c) > v && IoU(sc.WindowAt(m, r, c), ref) >= 0.5) v = sc.At(r, c);
  }
  return v;
}

// Sub-cell refinement (refine_subcell): the best window's box moved and resized to the peak of
// a parabola through its score and its neighbours' in column, row, scale step and stretch step.
Box SubcellBox(const LandmarkModel& m, const std::vector<RefineScores>& all, const RefineScores& b, int r, int c,
               double scale_span, int n, const std::vector<double>& stretches) {
  const Box ref = b.WindowAt(m, r, c);
  Box box = ref;
  const double mid = b.At(r, c);
  if (c > 0 && c + 1 < b.cols) box.x += b.cell_x * ParabolaPeak(b.At(r, c - 1), mid, b.At(r, c + 1));
  if (r > 0 && r + 1 < b.rows) box.y += b.cell_y * ParabolaPeak(b.At(r - 1, c), mid, b.At(r + 1, c));
  const double lo_s = NeighbourBest(m, all, b.j - 1, b.stretch, ref), hi_s = NeighbourBest(m, all, b.j + 1, b.stretch, ref);
  if (std::isfinite(lo_s) && std::isfinite(hi_s)) {
    const double f = std::pow(scale_span, ParabolaPeak(lo_s, mid, hi_s) / n);
    box = Scaled(box, f, f, 0);
  }
  const size_t i = size_t(std::find(stretches.begin(), stretches.end(), b.stretch) - stretches.begin());
  if (i > 0 && i + 1 < stretches.size()) {
    const double lo = NeighbourBest(m, all, b.j, stretches[i - 1], ref), hi = NeighbourBest(m, all, b.j, stretches[i + 1], ref);
    if (std::isfinite(lo) && std::isfinite(hi)) {
      const double t = ParabolaPeak(lo, mid, hi);
      const double k = std::pow((t > 0 ? stretches[i + 1] : stretches[i - 1]) / b.stretch, std::abs(t));
      box = Scaled(box, 1 / k, 1, 0);
    }
  }
  return box;
}

}  // namespace

Box RefineBox(const LandmarkModel& m, const cv::Mat& image, const Best& best, const DetectorOptions& o,
              double pano_width) {
  const int n = o.refinement.steps;
  if (n <= 0 || !best.found) return best.box;
  const bool wrap = pano_width > 0;
  // Scales: the level's ± stretch_scale_every steps (the stretched grid's spacing) in 2n + 1
  // points; stretches: a factor kRefineStretchSpan each side in 2n + 1 points, within
  // [1, the largest trained stretch].
  const double scale_span = std::pow(o.pyramid.scale_step, best.stretch > 1 ? o.pyramid.stretch_scale_every : 1);
  const std::vector<double> stretches = RefineStretches(best.stretch, n, o);
  // The crop: the box and one box of context each side (plus 2 cells), whole rows band.
  const double big_cell = o.pyramid.cell * best.scale * scale_span;
  const int x0 = int(std::floor(best.box.x - best.box.w - 2 * big_cell));
  const int w = int(std::ceil(3 * best.box.w + 4 * big_cell));
  const int y0 = std::max(0, int(std::floor(best.box.y - 0.5 * best.box.h - 2 * big_cell)));
  const int y1 = std::min(image.rows, int(std::ceil(best.box.y + 1.5 * best.box.h + 2 * big_cell)));
  if (y1 - y0 < 2 * o.pyramid.cell || w < 2 * o.pyramid.cell) return best.box;
  const cv::Mat crop = CropWrapped(image, x0, y0, std::min(w, wrap ? image.cols : w), y1 - y0, wrap);
  const Box local{best.box.x - x0, best.box.y - y0, best.box.w, best.box.h};
  thread_local std::vector<RefineScores> all;
  thread_local std::vector<Level> levels;
  all.clear();
  double best_score = -1e30;
  int bi = -1, br = 0, bc = 0;
  for (int j = -n; j <= n; ++j) {
    const double s = best.scale * std::pow(scale_span, double(j) / n);
    if (crop.rows / s < o.pyramid.cell * 2 || crop.cols / s < o.pyramid.cell * 2) continue;
    std::vector<double> ks;
    for (double k : stretches)
      if (k == 1 || o.pyramid.cell * s / k >= kRefineCellFactor * o.pyramid.min_stretched_cell) ks.push_back(k);
    levels.resize(ks.size());
    MakeLevels(crop, s, ks, o, false, m.cells_w, levels.data());
    for (size_t i = 0; i < ks.size(); ++i) {
      const Level& level = levels[i];
      RefineScores sc{j, ks[i], level.cell_x, level.cell_y, level.y0,
                      level.rows() - m.cells_h + 1, level.cols() - m.cells_w + 1, {}};
      if (sc.rows <= 0 || sc.cols <= 0) continue;
      sc.grid.resize(size_t(sc.rows) * size_t(sc.cols));
      ScanWindows(m, level, 0, sc.rows, sc.cols, [&](int r, int c, float score) {
        sc.grid[size_t(r) * size_t(sc.cols) + size_t(c)] = score;
        if (score <= best_score || IoU(WindowBox(m, level, r, c, 0), local) < o.mining.negative_iou) return;
        best_score = score;
        bi = int(all.size()), br = r, bc = c;
      });
      all.push_back(std::move(sc));
    }
  }
  if (bi < 0) return best.box;
  const RefineScores& b = all[size_t(bi)];
  const Box box = o.refinement.subcell ? SubcellBox(m, all, b, br, bc, scale_span, n, stretches) : b.WindowAt(m, br, bc);
  Box out{box.x + x0, box.y + y0, box.w, box.h};
  if (wrap) out.x = WrapX(out.x, pano_width);
  return out;
}

}  // namespace slowmark::detector
