#include "core/geometry.h"

#include <algorithm>
#include <cmath>

namespace slowmark {

namespace {
double PlainIoU(const Box& a, const Box& b) {
  const double ix = std::max(0.0, std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x));
  const double iy = std::max(0.0, std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y));
  const double inter = ix * iy;
  const double uni = a.Area() + b.Area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}
}  // namespace

double IoU(const Box& a, const Box& b, double panorama_width) {
  if (panorama_width <= 0) return PlainIoU(a, b);
  // On the cylinder a box covers its columns modulo W, so the overlap is the sum over every
  // shift of b by a multiple of W (both widths capped at W).
  const double W = panorama_width;
  const double aw = std::min(a.w, W), bw = std::min(b.w, W);
  const double iy = std::max(0.0, std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y));
  double ix = 0;
  const long first = long(std::floor((a.x - b.x - bw) / W));
  const long last = long(std::ceil((a.x + aw - b.x) / W));
  for (long s = first; s <= last; ++s) {
    const double bx = b.x + double(s) * W;
    ix += std::max(0.0, std::min(a.x + aw, bx + bw) - std::max(a.x, bx));
  }
  const double inter = ix * iy;
  const double uni = aw * a.h + bw * b.h - inter;
  return uni > 0 ? inter / uni : 0.0;
}

Eigen::Matrix3d CameraFromRobotForward() {
  Eigen::Matrix3d r;
  r << 0, -1, 0,  //
      0, 0, -1,   //
      1, 0, 0;
  return r;
}

}  // namespace slowmark
