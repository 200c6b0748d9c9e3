#include "localize/binary/pose_particles.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/error.h"

namespace slowmark::binary {

double EffectiveSampleSize(const std::vector<double>& w) {
  double sum = 0, sum2 = 0;
  for (double v : w) {
    sum += v;
    sum2 += v * v;
  }
  return sum2 > 0 ? sum * sum / sum2 : 0.0;
}

void LowVarianceResample(const std::vector<double>& w, double u, std::vector<int>* chosen) {
  const size_t n = w.size();
  chosen->resize(n);
  double total = 0;
  for (double v : w) total += v;
  SLOWMARK_CHECK(total > 0 && n > 0) << "resampling needs positive weights";
  const double step = total / double(n);
  double r = u * step, c = w[0];
  size_t i = 0;
  for (size_t m = 0; m < n; ++m) {
    const double target = r + double(m) * step;
    while (c < target && i + 1 < n) c += w[++i];
    (*chosen)[m] = int(i);
  }
}

void PoseParticles::Resize(size_t n) {
  for (std::vector<double>* v : {&x, &y, &yaw, &nx_, &ny_, &nyaw_}) v->assign(n, 0.0);
  w.assign(n, n ? 1.0 / double(n) : 0.0);
  chosen_.reserve(n);
}

void PoseParticles::SetUniformWeights() { std::fill(w.begin(), w.end(), 1.0 / double(w.size())); }

double PoseParticles::Normalize() {
  double total = 0;
  for (double v : w) total += v;
  if (!(total > 0)) return total;
  const double inv = 1.0 / total;
  for (double& v : w) v *= inv;
  return total;
}

void PoseParticles::Resample(double u) {
  LowVarianceResample(w, u, &chosen_);
  for (size_t m = 0; m < w.size(); ++m) {
    const size_t i = size_t(chosen_[m]);
    nx_[m] = x[i];
    ny_[m] = y[i];
    nyaw_[m] = yaw[i];
  }
  x.swap(nx_);
  y.swap(ny_);
  yaw.swap(nyaw_);
  SetUniformWeights();
}

void ModeFinder::Bin(double px, double py, long* bx, long* by) const {
  *bx = std::min(cols_ - 1, long((px - min_x_) / radius_));
  *by = std::min(rows_ - 1, long((py - min_y_) / radius_));
}

bool ModeFinder::Contains(double px, double py) const {
  if (!binned_) return true;
  long bx, by;
  Bin(px, py, &bx, &by);
  return std::abs(bx - best_x_) <= 1 && std::abs(by - best_y_) <= 1;
}

ModeCluster ModeFinder::Find(const double* px, const double* py, const double* w, size_t n, double radius) {
  radius_ = radius;
  double max_x = -1e300, max_y = -1e300;
  min_x_ = 1e300;
  min_y_ = 1e300;
  for (size_t i = 0; i < n; ++i) {
    min_x_ = std::min(min_x_, px[i]);
    min_y_ = std::min(min_y_, py[i]);
    max_x = std::max(max_x, px[i]);
    max_y = std::max(max_y, py[i]);
  }
  cols_ = long((max_x - min_x_) / radius) + 1;
  rows_ = long((max_y - min_y_) / radius) + 1;
  binned_ = cols_ * rows_ <= 4'000'000L;
  best_x_ = best_y_ = 0;
  if (binned_) {
    bins_.assign(size_t(cols_ * rows_), 0.0);
    for (size_t i = 0; i < n; ++i) {
      long bx, by;
      Bin(px[i], py[i], &bx, &by);
      bins_[size_t(by * cols_ + bx)] += w[i];
    }
    double best = -1;  // the mode of the 3 × 3 box sums
    for (long by = 0; by < rows_; ++by)
      for (long bx = 0; bx < cols_; ++bx) {
        if (bins_[size_t(by * cols_ + bx)] == 0) continue;
        double s = 0;
        for (long y = std::max(0L, by - 1); y <= std::min(rows_ - 1, by + 1); ++y)
          for (long x = std::max(0L, bx - 1); x <= std::min(cols_ - 1, bx + 1); ++x) s += bins_[size_t(y * cols_ + x)];
        if (s > best) best = s, best_x_ = bx, best_y_ = by;
      }
  }
  ModeCluster c;
  double sw = 0, sx = 0, sy = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!Contains(px[i], py[i])) continue;
    sw += w[i];
    sx += w[i] * px[i];
    sy += w[i] * py[i];
  }
  if (!(sw > 0)) return c;
  c.x = sx / sw;
  c.y = sy / sw;
  c.mass = sw;
  for (size_t i = 0; i < n; ++i) {
    if (!Contains(px[i], py[i])) continue;
    const double dx = px[i] - c.x, dy = py[i] - c.y;
    c.cxx += w[i] * dx * dx;
    c.cxy += w[i] * dx * dy;
    c.cyy += w[i] * dy * dy;
  }
  c.cxx /= sw;
  c.cxy /= sw;
  c.cyy /= sw;
  c.spread = std::sqrt(c.cxx + c.cyy);
  return c;
}

}  // namespace slowmark::binary
