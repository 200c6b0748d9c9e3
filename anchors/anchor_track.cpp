#include "anchors/anchor_track.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <optional>

#include "core/parallel_for.h"
#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark {
namespace {

bool IsPanorama(const Recording& recording) {
  return recording.info.camera.type == CameraModelType::kPanorama;
}

// Rolls a panorama by `shift` columns: out[c] = in[(c - shift) mod width].
cv::Mat Roll(const cv::Mat& image, int shift) {
  const int width = image.cols;
  const int s = WrapIndex(shift, width);
  if (s == 0) return image;
  cv::Mat out;
  cv::hconcat(image.colRange(width - s, width), image.colRange(0, width - s), out);
  return out;
}

cv::Ptr<cv::Tracker> MakeTracker(const std::string& name) {
  if (name == "kcf") return cv::TrackerKCF::create();
  return cv::TrackerCSRT::create();
}

// The frames a tracker sees: rolled (panorama) and upsampled, with the box mapping.
class TrackerView {
 public:
  TrackerView(const Recording& recording, const Box& start, int upsample)
      : recording_(recording), panorama_(IsPanorama(recording)), upsample_(upsample) {
    width_ = recording.info.camera.width;
    shift_ = panorama_ ? int(std::lround(0.5 * width_ - start.CenterX())) : 0;
  }
  cv::Mat Frame(size_t index) const {
    cv::Mat image = recording_.LoadImage(index);
    if (panorama_) image = Roll(image, shift_);
    if (upsample_ > 1) cv::resize(image, image, cv::Size(), upsample_, upsample_, cv::INTER_LINEAR);
    return image;
  }
  cv::Rect ToView(const Box& b) const {
    const double x = panorama_ ? WrapX(b.x + shift_, width_) : b.x;
    return cv::Rect(int(std::lround(x * upsample_)), int(std::lround(b.y * upsample_)),
                    std::max(1, int(std::lround(b.w * upsample_))), std::max(1, int(std::lround(b.h * upsample_))));
  }
  Box FromView(const cv::Rect& r) const {
    Box b{double(r.x) / upsample_, double(r.y) / upsample_, double(r.width) / upsample_,
          double(r.height) / upsample_};
    b.x = panorama_ ? WrapX(b.x - shift_, width_) : b.x;
    return b;
  }

 private:
  const Recording& recording_;
  bool panorama_;
  int upsample_;
  int width_ = 0;
  int shift_ = 0;
};

// Tracks from frame index `start` (box known) for up to `steps` frames in direction `dir`
// (+1 / -1). Returns the boxes of the frames reached, in order; stops early on failure.
std::vector<Box> RunTracker(const Recording& recording, size_t start, const Box& start_box, int dir, int steps,
                            const AnchorTrackOptions& options) {
  std::vector<Box> boxes;
  const TrackerView view(recording, start_box, options.upsample);
  cv::Ptr<cv::Tracker> tracker = MakeTracker(options.tracker);
  tracker->init(view.Frame(start), view.ToView(start_box));
  const double height = recording.info.camera.height;
  const double area0 = start_box.Area();
  for (int k = 1; k <= steps; ++k) {
    const long index = long(start) + dir * k;
    if (index < 0 || index >= long(recording.frames.size())) break;
    cv::Rect r;
    if (!tracker->update(view.Frame(size_t(index)), r)) break;
    const Box b = view.FromView(r);
    if (b.w <= 0 || b.h <= 0 || b.y < -0.5 || b.y + b.h > height + 0.5) break;
    const double change = b.Area() / area0;
    if (change > options.max_area_change || change < 1.0 / options.max_area_change) break;
    if (!IsPanorama(recording) && (b.x < -0.5 || b.x + b.w > recording.info.camera.width + 0.5)) break;
    boxes.push_back(b);
  }
  return boxes;
}

// Linear blend of two boxes, x taken on the cylinder for panoramas (weight wa on a).
Box Blend(const Box& a, const Box& b, double wa, double panorama_width) {
  const double bx = panorama_width > 0 ? UnwrapNear(b.x, a.x, panorama_width) : b.x;
  Box out{wa * a.x + (1 - wa) * bx, wa * a.y + (1 - wa) * b.y, wa * a.w + (1 - wa) * b.w, wa * a.h + (1 - wa) * b.h};
  if (panorama_width > 0) out.x = WrapX(out.x, panorama_width);
  return out;
}

// One unit of tracking work: the frames strictly between two frame indices of one anchor id.
struct Gap {
  int id = 0;
  long before = -1, after = -1;  // frame indices of the bounding detections (-1: none)
  Box before_box, after_box;
};

struct GapResult {
  std::vector<AnchorRow> rows;
  bool rejected_forward = false, rejected_backward = false;
};

GapResult FillGap(const Recording& recording, const Gap& gap, const AnchorTrackOptions& options) {
  GapResult result;
  const double pano_width = IsPanorama(recording) ? recording.info.camera.width : 0.0;
  const long first = gap.before >= 0 ? gap.before + 1 : 0;
  const long last = gap.after >= 0 ? gap.after - 1 : long(recording.frames.size()) - 1;
  const long length = last - first + 1;
  if (length <= 0) return result;
  std::map<long, Box> forward, backward;
  double forward_iou = 0, backward_iou = 0;
  const bool verified = gap.before >= 0 && gap.after >= 0 && length <= options.max_gap;
  if (verified) {
    const std::vector<Box> f = RunTracker(recording, size_t(gap.before), gap.before_box, +1, int(length + 1), options);
    if (long(f.size()) == length + 1) forward_iou = IoU(f.back(), gap.after_box, pano_width);
    if (forward_iou >= options.min_end_iou) {
      for (long k = 0; k < length; ++k) forward[first + k] = f[size_t(k)];
    } else {
      result.rejected_forward = true;
    }
    const std::vector<Box> b = RunTracker(recording, size_t(gap.after), gap.after_box, -1, int(length + 1), options);
    if (long(b.size()) == length + 1) backward_iou = IoU(b.back(), gap.before_box, pano_width);
    if (backward_iou >= options.min_end_iou) {
      for (long k = 0; k < length; ++k) backward[last - k] = b[size_t(k)];
    } else {
      result.rejected_backward = true;
    }
  } else if (options.max_extension > 0) {
    const int steps = int(std::min<long>(options.max_extension, length));
    if (gap.before >= 0) {
      const std::vector<Box> f = RunTracker(recording, size_t(gap.before), gap.before_box, +1, steps, options);
      for (size_t k = 0; k < f.size(); ++k) forward[first + long(k)] = f[k];
    }
    if (gap.after >= 0) {
      const std::vector<Box> b = RunTracker(recording, size_t(gap.after), gap.after_box, -1, steps, options);
      for (size_t k = 0; k < b.size(); ++k) backward[last - long(k)] = b[k];
    }
  }
  for (long index = first; index <= last; ++index) {
    const auto f = forward.find(index), b = backward.find(index);
    if (f == forward.end() && b == backward.end()) continue;
    AnchorRow row;
    row.frame = recording.frames[size_t(index)].frame;
    row.id = gap.id;
    row.source = AnchorSource::kTracker;
    if (f != forward.end() && b != backward.end()) {
      const double wa = double(gap.after - index) / double(gap.after - gap.before);
      row.box = Blend(f->second, b->second, wa, pano_width);
      row.score = std::min(forward_iou, backward_iou);
    } else {
      row.box = f != forward.end() ? f->second : b->second;
      row.score = f != forward.end() ? forward_iou : backward_iou;
    }
    result.rows.push_back(row);
  }
  return result;
}

std::vector<Gap> FindGaps(const Recording& recording, const std::vector<AnchorRow>& detections) {
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<int, std::vector<std::pair<long, Box>>> by_id;
  for (const AnchorRow& d : detections) {
    const auto it = index_of.find(d.frame);
    if (it == index_of.end())
      throw Error("anchors: anchor " + std::to_string(d.id) + ": " + FrameNotInRecording(d.frame, recording));
    by_id[d.id].push_back({long(it->second), d.box});
  }
  std::vector<Gap> gaps;
  const long n = long(recording.frames.size());
  for (auto& [id, track] : by_id) {
    std::sort(track.begin(), track.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Gap head{id, -1, track.front().first, {}, track.front().second};
    if (head.after > 0) gaps.push_back(head);
    for (size_t k = 0; k + 1 < track.size(); ++k)
      if (track[k + 1].first > track[k].first + 1)
        gaps.push_back({id, track[k].first, track[k + 1].first, track[k].second, track[k + 1].second});
    Gap tail{id, track.back().first, -1, track.back().second, {}};
    if (tail.before < n - 1) gaps.push_back(tail);
  }
  return gaps;
}

}  // namespace

void AnchorTrackOptions::Check() const {
  CheckOption(tracker == "csrt" || tracker == "kcf", "AnchorTrackOptions", "tracker", "must be csrt or kcf", tracker);
  CheckOption(max_gap >= 1 && max_gap <= kMaxFrames, "AnchorTrackOptions", "max_gap",
              "must be 1..1000000 frame", max_gap);
  CheckOption(max_extension >= 0 && max_extension <= kMaxFrames, "AnchorTrackOptions", "max_extension",
              "must be 0..1000000 frames", max_extension);
  CheckOption(min_end_iou > 0 && min_end_iou <= 1, "AnchorTrackOptions", "min_end_iou", "must be in (0, 1]",
              min_end_iou);
  CheckOption(max_area_change > 1, "AnchorTrackOptions", "max_area_change", "must be > 1", max_area_change);
  CheckOption(upsample >= 1 && upsample <= 4, "AnchorTrackOptions", "upsample", "must be 1..4", upsample);
  CheckOption(threads >= 0 && threads <= kMaxThreads, "AnchorTrackOptions", "threads", "must be 0..1024", threads);
}

std::vector<AnchorRow> DetectAnchors(const Recording& recording, const AnchorDetectorFactory& make_detector,
                                     const AnchorTrackOptions& options) {
  options.Check();
  const int n = int(recording.frames.size());
  int threads = options.threads > 0 ? options.threads : HardwareThreads();
  threads = std::max(1, std::min(threads, n));
  std::vector<std::unique_ptr<AnchorDetector>> detectors;
  for (int t = 0; t < threads; ++t) detectors.push_back(make_detector());
  std::vector<std::vector<AnchorRow>> per_frame(static_cast<size_t>(n));
  ProgressOptions progress_options = DefaultProgressOptions();
  Progress progress("detect anchors", n, progress_options);
  const bool panorama = IsPanorama(recording);
  // One worker per detector: each claims frames from a shared counter.
  std::atomic<int> next_detector{0};
  std::atomic<int> next_frame{0};
  ParallelFor(threads, threads, [&](int) {
    AnchorDetector& detector = *detectors[size_t(next_detector++)];
    for (int i = next_frame++; i < n; i = next_frame++) {
      const cv::Mat image = recording.LoadImage(size_t(i));
      std::map<int, AnchorRow> best;
      for (const AnchorDetection& d : detector.Detect(image, panorama)) {
        AnchorRow row{recording.frames[size_t(i)].frame, d.id, d.box, AnchorSource::kDetector, d.score};
        if (panorama) row.box.x = WrapX(row.box.x, recording.info.camera.width);
        row.corners = d.corners;
        for (Eigen::Vector2d& c : *row.corners) c.x() += row.box.x - d.box.x;  // wrapped like the box
        auto it = best.find(d.id);
        if (it == best.end() || it->second.score < row.score) best[d.id] = row;
      }
      for (auto& [id, row] : best) per_frame[size_t(i)].push_back(row);
      progress.Advance();
    }
  });
  progress.Finish();
  std::vector<AnchorRow> rows;
  for (auto& f : per_frame) rows.insert(rows.end(), f.begin(), f.end());
  return rows;
}

std::vector<AnchorRow> FillAnchorGaps(const Recording& recording, const std::vector<AnchorRow>& detections,
                                      const AnchorTrackOptions& options, AnchorTrackReport* report) {
  options.Check();
  const std::vector<Gap> gaps = FindGaps(recording, detections);
  std::vector<GapResult> results(gaps.size());
  ProgressOptions progress_options = DefaultProgressOptions();
  Progress progress("track anchor gaps", long(gaps.size()), progress_options);
  ParallelFor(int(gaps.size()), options.threads, [&](int g) {
    results[size_t(g)] = FillGap(recording, gaps[size_t(g)], options);
    progress.Advance();
  });
  progress.Finish();
  std::vector<AnchorRow> rows = detections;
  AnchorTrackReport r;
  r.frames = long(recording.frames.size());
  r.detections = long(detections.size());
  r.gaps = long(gaps.size());
  for (const GapResult& g : results) {
    rows.insert(rows.end(), g.rows.begin(), g.rows.end());
    r.tracked += long(g.rows.size());
    r.fills_rejected += int(g.rejected_forward) + int(g.rejected_backward);
  }
  std::sort(rows.begin(), rows.end(), [](const AnchorRow& a, const AnchorRow& b) {
    return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
  });
  if (report) *report = r;
  return rows;
}

std::vector<AnchorRow> TrackAnchors(const Recording& recording, const AnchorDetectorFactory& make_detector,
                                    const AnchorTrackOptions& options, AnchorTrackReport* report) {
  std::vector<AnchorRow> rows = DetectAnchors(recording, make_detector, options);
  if (options.track) return FillAnchorGaps(recording, rows, options, report);
  if (report) {
    *report = {};
    report->frames = long(recording.frames.size());
    report->detections = long(rows.size());
  }
  return rows;
}

}  // namespace slowmark
