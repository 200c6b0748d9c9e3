#include "core/image_crop.h"

#include <algorithm>
#include <cstring>

#include "core/geometry.h"

namespace slowmark {

cv::Mat CropWrapped(const cv::Mat& image, int x0, int y0, int w, int h, bool panorama) {
  cv::Mat out(h, w, image.type());
  const size_t pixel = image.elemSize();
  for (int dy = 0; dy < h; ++dy) {
    const uchar* src = image.ptr<uchar>(std::clamp(y0 + dy, 0, image.rows - 1));
    uchar* dst = out.ptr<uchar>(dy);
    for (int dx = 0; dx < w;) {  // contiguous runs of source columns
      const int at = x0 + dx;
      int from = at, run = 1;
      if (panorama) {
        from = WrapIndex(at, image.cols);
        run = std::min(w - dx, image.cols - from);
      } else if (at < 0 || at >= image.cols) {  // outside: the border column repeated
        from = std::clamp(at, 0, image.cols - 1);
      } else {
        run = std::min(w - dx, image.cols - at);
      }
      std::memcpy(dst + size_t(dx) * pixel, src + size_t(from) * pixel, size_t(run) * pixel);
      dx += run;
    }
  }
  return out;
}

}  // namespace slowmark
