#include "core/geometry.h"

#include <algorithm>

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
  double best = 0;
  for (int s = -1; s <= 1; ++s) {
    Box shifted = b;
    shifted.x += s * panorama_width;
    best = std::max(best, PlainIoU(a, shifted));
  }
  return best;
}

Eigen::Matrix3d CameraFromRobotForward() {
  Eigen::Matrix3d r;
  r << 0, -1, 0,  //
      0, 0, -1,   //
      1, 0, 0;
  return r;
}

}  // namespace slowmark
