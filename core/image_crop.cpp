#include "core/image_crop.h"

#include <algorithm>

namespace slowmark {

cv::Mat CropWrapped(const cv::Mat& image, int x0, int y0, int w, int h, bool panorama) {
  cv::Mat out(h, w, image.type());
  const size_t pixel = image.elemSize();
  for (int dy = 0; dy < h; ++dy) {
    const uchar* src = image.ptr<uchar>(std::clamp(y0 + dy, 0, image.rows - 1));
    uchar* dst = out.ptr<uchar>(dy);
    for (int dx = 0; dx < w; ++dx) {
      int sx = x0 + dx;
      sx = panorama ? ((sx % image.cols) + image.cols) % image.cols : std::clamp(sx, 0, image.cols - 1);
      std::copy(src + size_t(sx) * pixel, src + size_t(sx + 1) * pixel, dst + size_t(dx) * pixel);
    }
  }
  return out;
}

}  // namespace slowmark
