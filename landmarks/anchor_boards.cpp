#include "landmarks/anchor_boards.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/options.h"

namespace slowmark {

void AnchorBoardOptions::Check() const {
  CheckOption(left >= 0.5 && left <= 5, "AnchorBoardOptions", "left", "must be in [0.5, 5] tag sides", left);
  CheckOption(right >= 0.5 && right <= 5, "AnchorBoardOptions", "right", "must be in [0.5, 5] tag sides", right);
  CheckOption(top >= 0.5 && top <= 5, "AnchorBoardOptions", "top", "must be in [0.5, 5] tag sides", top);
  CheckOption(bottom >= 0.5 && bottom <= 5, "AnchorBoardOptions", "bottom", "must be in [0.5, 5] tag sides", bottom);
  CheckOption(feather_px >= 0 && feather_px <= 5, "AnchorBoardOptions", "feather_px", "must be in [0, 5]", feather_px);
}

namespace {

// The tag's centre and its sides as image vectors: `right` along its top edge, `down` along
// its left edge (one tag side each).
struct TagFrame {
  Eigen::Vector2d centre, right, down;
};

TagFrame FromBox(const Box& b) {
  return {{b.CenterX(), b.CenterY()}, {b.w, 0}, {0, b.h}};
}

TagFrame FromCorners(std::array<Eigen::Vector2d, 4> c) {
  // Any order: the two upper corners first, each pair left to right.
  std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.y() < b.y(); });
  if (c[0].x() > c[1].x()) std::swap(c[0], c[1]);
  if (c[2].x() > c[3].x()) std::swap(c[2], c[3]);
  const Eigen::Vector2d tl = c[0], tr = c[1], bl = c[2], br = c[3];
  return {0.25 * (tl + tr + bl + br), 0.5 * (tr + br) - 0.5 * (tl + bl), 0.5 * (bl + br) - 0.5 * (tl + tr)};
}

// The tag's box for a label, by inverting its spec in box units.
TagFrame FromLabel(const LandmarkSpec& s, const Box& label) {
  const double tw = label.w / s.width, th = label.h / s.height;
  const Box tag{label.CenterX() - s.offset_x * tw - 0.5 * tw, label.CenterY() - s.offset_y * th - 0.5 * th, tw, th};
  return FromBox(tag);
}

AnchorBoard BoardOf(const TagFrame& t, int fill_from, const AnchorBoardOptions& o) {
  AnchorBoard b;
  b.fill_from = fill_from;
  b.quad = {t.centre - o.left * t.right - o.top * t.down, t.centre + o.right * t.right - o.top * t.down,
            t.centre + o.right * t.right + o.bottom * t.down, t.centre - o.left * t.right + o.bottom * t.down};
  return b;
}

// Column x of a `width`-wide image: wrapped on a panorama, clamped otherwise.
int Column(int x, int width, bool wrap) {
  if (wrap) return WrapIndex(x, width);
  return std::clamp(x, 0, width - 1);
}

}  // namespace

AnchorBoards::AnchorBoards(const Recording& recording, const std::vector<LabelRow>& labels,
                           const std::vector<LandmarkSpec>& specs, const std::vector<AnchorRow>& anchors,
                           const AnchorBoardOptions& options)
    : options_(options) {
  options.Check();
  wrap_ = recording.info.camera.type == CameraModelType::kPanorama;
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<int, const LandmarkSpec*> spec_of;
  std::map<int, int> fill_side;  // per anchor id: away from (the first of) its landmarks
  for (const LandmarkSpec& s : specs) {
    spec_of[s.id] = &s;
    fill_side.emplace(s.anchor, s.offset_x <= 0 ? 1 : -1);
  }
  auto side = [&](int anchor) {
    const auto it = fill_side.find(anchor);
    return it == fill_side.end() ? 1 : it->second;
  };
  std::map<std::pair<size_t, int>, TagFrame> tags;  // (index, anchor id)
  for (const AnchorRow& a : anchors) {
    const auto it = index_of.find(a.frame);
    if (it == index_of.end()) continue;
    tags[{it->second, a.id}] = a.corners ? FromCorners(*a.corners) : FromBox(a.box);
  }
  for (const LabelRow& l : labels) {
    const auto it = index_of.find(l.frame);
    if (it == index_of.end()) continue;
    keep_[it->second].push_back(l.box);
    const auto s = spec_of.find(l.landmark);
    if (s == spec_of.end()) continue;
    tags.emplace(std::make_pair(it->second, s->second->anchor), FromLabel(*s->second, l.box));
  }
  for (const auto& [key, tag] : tags) boards_[key.first].push_back(BoardOf(tag, side(key.second), options_));
}

const std::vector<AnchorBoard>& AnchorBoards::BoardsAt(size_t index) const {
  static const std::vector<AnchorBoard> kNone;
  const auto it = boards_.find(index);
  return it == boards_.end() ? kNone : it->second;
}

void AnchorBoards::Hide(size_t index, cv::Mat* image) const {
  if (!options_.hide) return;
  const auto it = boards_.find(index);
  if (it == boards_.end()) return;
  const auto keep_it = keep_.find(index);
  const int width = image->cols, height = image->rows, ch = image->channels();
  for (const AnchorBoard& b : it->second) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& p : b.quad) {
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
    const int pad = 3 + int(std::ceil(3 * options_.feather_px));
    const int shift = b.fill_from * (int(std::ceil(1.15 * (x1 - x0))) + 2);
    // The destination columns [dx0, dx1) and rows [ry0, ry1); the strip adds the source's.
    const int dx0 = int(std::floor(x0)) - pad, dx1 = int(std::ceil(x1)) + pad + 1;
    const int ry0 = std::max(0, int(std::floor(y0)) - pad), ry1 = std::min(height, int(std::ceil(y1)) + pad + 1);
    if (ry1 <= ry0 || dx1 - dx0 > width) continue;
    const int sx0 = dx0 + std::min(0, shift), sx1 = dx1 + std::max(0, shift);
    // Mask over the destination, in its own coordinates.
    cv::Mat mask = cv::Mat::zeros(ry1 - ry0, dx1 - dx0, CV_8U);
    std::array<cv::Point, 4> poly;
    for (int k = 0; k < 4; ++k)
      poly[size_t(k)] = {int(std::lround(b.quad[size_t(k)].x() - dx0)), int(std::lround(b.quad[size_t(k)].y() - ry0))};
    cv::fillConvexPoly(mask, poly.data(), 4, cv::Scalar(255));
    cv::dilate(mask, mask, cv::Mat(), {-1, -1}, 2);
    cv::Mat weight;
    mask.convertTo(weight, CV_32F, 1.0 / 255);
    if (options_.feather_px > 0) cv::GaussianBlur(weight, weight, {0, 0}, options_.feather_px);
    if (keep_it != keep_.end())
      for (const Box& k : keep_it->second)
        for (int c = -1; c <= 1; ++c) {  // the box and its copies one panorama width either side
          if (c != 0 && !wrap_) continue;
          const cv::Rect r(int(std::floor(k.x + c * width)) - dx0, int(std::floor(k.y)) - ry0, int(std::ceil(k.w)) + 2,
                           int(std::ceil(k.h)) + 2);
          const cv::Rect in = r & cv::Rect(0, 0, weight.cols, weight.rows);
          if (in.area() > 0) weight(in).setTo(0);
        }
    // The strip: the columns the blend reads, copied once (wrapped or clamped).
    cv::Mat strip(ry1 - ry0, sx1 - sx0, image->type());
    for (int x = sx0; x < sx1; ++x)
      image->col(Column(x, width, wrap_)).rowRange(ry0, ry1).copyTo(strip.col(x - sx0));
    for (int y = 0; y < weight.rows; ++y) {
      const float* w = weight.ptr<float>(y);
      const uchar* src = strip.ptr<uchar>(y);
      uchar* dst = image->ptr<uchar>(ry0 + y);
      for (int x = 0; x < weight.cols; ++x) {
        if (w[x] <= 0) continue;
        const int col = dx0 + x;
        if (!wrap_ && (col < 0 || col >= width)) continue;
        const uchar* here = src + (col - sx0) * ch;
        const uchar* there = src + (col + shift - sx0) * ch;
        uchar* out = dst + Column(col, width, wrap_) * ch;
        for (int c = 0; c < ch; ++c) out[c] = cv::saturate_cast<uchar>((1 - w[x]) * here[c] + w[x] * there[c]);
      }
    }
  }
}

}  // namespace slowmark
