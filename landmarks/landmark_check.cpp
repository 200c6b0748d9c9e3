#include "landmarks/landmark_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "core/parallel_for.h"
#include "core/limits.h"
#include "core/coverage.h"
#include "core/lawn.h"
#include "core/image_crop.h"
#include "core/options.h"
#include "landmarks/define.h"
#include "landmarks/labels.h"

namespace slowmark {

void LandmarkCheckOptions::Check() const {
  CheckOption(sample_frames >= 1 && sample_frames <= kMaxFrames, "LandmarkCheckOptions", "sample_frames",
              "must be 1..1000000", sample_frames);
  CheckOption(min_box_px >= 2, "LandmarkCheckOptions", "min_box_px", "must be >= 2 px", min_box_px);
  CheckOption(parallax_gap >= 1 && parallax_gap <= kMaxFrames, "LandmarkCheckOptions", "parallax_gap",
              "must be 1..1000000 frame", parallax_gap);
  CheckOption(unusable_distinctiveness <= weak_distinctiveness, "LandmarkCheckOptions", "unusable_distinctiveness",
              "must be <= weak_distinctiveness", unusable_distinctiveness);
  CheckOption(unusable_in_image <= weak_in_image, "LandmarkCheckOptions", "unusable_in_image",
              "must be <= weak_in_image", unusable_in_image);
  CheckOption(weak_parallax > 0, "LandmarkCheckOptions", "weak_parallax", "must be > 0", weak_parallax);
}

nlohmann::json LandmarkCheck::ToJson() const {
  nlohmann::json j = verdict.ToJson();
  j.update({{"landmark", landmark}, {"anchor_frames", anchor_frames}, {"labelled_frames", labelled_frames},
            {"in_image", in_image}, {"distinctiveness", distinctiveness},
            {"distinctiveness_frames", distinctiveness_frames}, {"parallax", parallax},
            {"parallax_pairs", parallax_pairs}});
  return j;
}

namespace {

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

cv::Mat Grey(const Recording& rec, size_t index) {
  cv::Mat grey;
  cv::cvtColor(rec.LoadImage(index), grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// Distinctiveness in colour: the largest of define.h's Distinctiveness on the image's CIELab
// channels (lightness with min_contrast, the two chroma channels with half of it). A green
// letter box on a beige brick wall has the wall's texture in grey, and stands out in chroma.
double ColourDistinctiveness(const cv::Mat& bgr, const Box& box, bool panorama, double min_contrast) {
  // OpenCV 4.6 builds its CIELab tables on the first conversion without a lock: workers that
  // start at once each build them, and all copies but one leak (LeakSanitizer reports them).
  // The first conversion runs once, alone; the others wait for it.
  static std::once_flag lab_tables;
  std::call_once(lab_tables, [] {
    cv::Mat lab;
    cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(0)), lab, cv::COLOR_BGR2Lab);
  });
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  std::vector<cv::Mat> channels;
  cv::split(lab, channels);
  double best = 0;
  for (size_t c = 0; c < channels.size(); ++c)
    best = std::max(best, Distinctiveness(channels[c], box, panorama, c == 0 ? min_contrast : 0.5 * min_contrast));
  return best;
}

// The shift (box sides) of the best match of frame a's patch in frame b, around b's label box;
// nullopt when the patches are too small or flat.
std::optional<double> ParallaxShift(const cv::Mat& a, const Box& box_a, const cv::Mat& b, const Box& box_b,
                                    bool panorama, double min_contrast) {
  const int w = int(std::lround(box_b.w)), h = int(std::lround(box_b.h));
  if (w < 6 || h < 6 || box_a.w < 6 || box_a.h < 6) return std::nullopt;
  cv::Mat patch = CropWrapped(a, int(std::lround(box_a.x)), int(std::lround(box_a.y)), int(std::lround(box_a.w)),
                              int(std::lround(box_a.h)), panorama);
  cv::resize(patch, patch, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::Scalar mean, stddev;
  cv::meanStdDev(patch, mean, stddev);
  if (stddev[0] < min_contrast) return std::nullopt;
  const int mx = w / 2, my = h / 2;
  const cv::Mat area = CropWrapped(b, int(std::lround(box_b.x)) - mx, int(std::lround(box_b.y)) - my, w + 2 * mx,
                                   h + 2 * my, panorama);
  cv::Mat response;
  cv::matchTemplate(area, patch, response, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(response, nullptr, nullptr, nullptr, &best);
  return std::hypot(best.x - mx, best.y - my) / std::max(w, h);
}

Verdict Judge(const LandmarkCheck& c, const LandmarkCheckOptions& o) {
  char reason[320];
  std::snprintf(reason, sizeof reason,
                "in the image in %.0f %% of its anchor's %ld frames, distinctiveness %.2f, parallax %.2f of its size "
                "(%d frame pairs)",
                100 * c.in_image, c.anchor_frames, c.distinctiveness, c.parallax, c.parallax_pairs);
  const std::string r = reason;
  const std::string other = "define another region: a box around one whole object that occurs once "
                            "(a window, a door, a sign), or --auto";
  if (c.in_image < o.unusable_in_image)
    return Verdict::Unusable(r + ": it is almost never in the image", "move it nearer the tag, or " + other);
  if (c.distinctiveness < o.unusable_distinctiveness)
    return Verdict::Unusable(r + ": its patch repeats along its row band (a plain or repeated texture)", other);
  if (c.distinctiveness < o.weak_distinctiveness)
    return Verdict::Weak(r + ": its patch has near copies elsewhere in the image", other);
  if (c.in_image < o.weak_in_image)
    return Verdict::Weak(r + ": it is cut off by the image in most of its frames", "move it nearer the tag, or " + other);
  if (c.parallax > o.weak_parallax)
    return Verdict::Weak(r + ": its content moves against the tag's plane (background, sky or something in front)",
                         "choose a region on the tag's own wall, or " + other);
  return Verdict::Ok(r);
}

}  // namespace

LandmarkCheck CheckLandmarkRegion(const Recording& rec, const std::vector<AnchorRow>& anchors, const LandmarkSpec& spec,
                                  const LandmarkCheckOptions& o) {
  o.Check();
  LabelReport report;
  const std::vector<LabelRow> labels = GenerateLabels(rec, anchors, {spec}, &report);
  LandmarkCheck c;
  c.landmark = spec.id;
  c.name = spec.name;
  c.anchor_frames = report.anchor_frames.empty() ? 0 : report.anchor_frames[0];
  c.labelled_frames = long(labels.size());
  c.in_image = c.anchor_frames > 0 ? double(c.labelled_frames) / double(c.anchor_frames) : 0;
  const bool panorama = rec.info.camera.type == CameraModelType::kPanorama;
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < rec.frames.size(); ++i) index_of[rec.frames[i].frame] = i;
  std::map<long, Box> label_of;
  std::vector<const LabelRow*> usable;
  for (const LabelRow& l : labels) {
    label_of[l.frame] = l.box;
    if (l.source == AnchorSource::kDetector && l.box.h >= o.min_box_px) usable.push_back(&l);
  }
  if (usable.empty())
    for (const LabelRow& l : labels) usable.push_back(&l);
  const int n = std::min<int>(o.sample_frames, int(usable.size()));
  std::vector<double> distinct(size_t(n), -1), shift(size_t(n), -1);
  ParallelFor(n, 0, [&](int k) {
    const LabelRow& l = *usable[size_t((long(k) * long(usable.size())) / n)];
    const cv::Mat image = rec.LoadImage(index_of.at(l.frame));
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    distinct[size_t(k)] = ColourDistinctiveness(image, l.box, panorama, o.min_contrast);
    for (long later = l.frame + o.parallax_gap; later <= l.frame + 3 * o.parallax_gap; ++later) {
      const auto it = label_of.find(later);
      if (it == label_of.end() || !index_of.count(later)) continue;
      if (const auto s = ParallaxShift(grey, l.box, Grey(rec, index_of.at(later)), it->second, panorama, o.min_contrast))
        shift[size_t(k)] = *s;
      break;
    }
  });
  std::vector<double> d, p;
  for (double v : distinct)
    if (v >= 0) d.push_back(v);
  for (double v : shift)
    if (v >= 0) p.push_back(v);
  c.distinctiveness = MedianOf(d);
  c.distinctiveness_frames = int(d.size());
  c.parallax = MedianOf(p);
  c.parallax_pairs = int(p.size());
  c.verdict = Judge(c, o);
  return c;
}

void LabelCheckOptions::Check() const {
  CheckOption(min_labels >= 1 && min_labels <= kMaxFrames, "LabelCheckOptions", "min_labels",
              "must be 1..1000000", min_labels);
  CheckOption(min_area_share >= 0 && min_area_share <= 1, "LabelCheckOptions", "min_area_share", "must be in [0, 1]",
              min_area_share);
  CheckOption(spread_samples >= 0 && spread_samples <= kMaxFrames, "LabelCheckOptions", "spread_samples",
              "must be 0..1000000", spread_samples);
}

nlohmann::json LabelCheck::ToJson() const {
  nlohmann::json j = verdict.ToJson();
  j.update({{"landmark", landmark}, {"labels", labels}, {"area_m2", area_m2}});
  if (area_share >= 0) j["area_share"] = area_share;
  if (appearance_spread >= 0) {
    j["appearance_spread"] = appearance_spread;
    j["appearance_samples"] = appearance_samples;
  }
  return j;
}

namespace {

// A labelled box as a 16 x 16 grey patch with zero mean and unit norm (empty when flat).
cv::Mat NormalizedPatch(const cv::Mat& image, const Box& box, bool panorama) {
  constexpr int kSide = 16;
  const cv::Mat crop = CropWrapped(image, int(std::lround(box.x)), int(std::lround(box.y)),
                                   std::max(1, int(std::lround(box.w))), std::max(1, int(std::lround(box.h))),
                                   panorama);
  cv::Mat grey, small;
  if (crop.channels() == 3) cv::cvtColor(crop, grey, cv::COLOR_BGR2GRAY); else grey = crop;
  cv::resize(grey, small, cv::Size(kSide, kSide), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_64F);
  small -= cv::mean(small)[0];
  const double norm = cv::norm(small);
  if (norm < 1e-6) return cv::Mat();
  return small / norm;
}

// Median 1 - NCC of up to `samples` evenly spaced labels to their mean patch.
void MeasureAppearanceSpread(const Recording& rec, const std::vector<const LabelRow*>& rows, int samples,
                             LabelCheck* c) {
  if (samples <= 0 || rows.empty()) return;
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < rec.frames.size(); ++i) index_of[rec.frames[i].frame] = i;
  const bool panorama = rec.info.camera.type == CameraModelType::kPanorama;
  const size_t n = std::min<size_t>(size_t(samples), rows.size());
  std::vector<cv::Mat> patches(n);
  ParallelFor(int(n), 0, [&](int k) {
    const LabelRow& row = *rows[size_t(k) * rows.size() / n];
    const auto it = index_of.find(row.frame);
    if (it != index_of.end()) patches[size_t(k)] = NormalizedPatch(rec.LoadImage(it->second), row.box, panorama);
  });
  std::vector<cv::Mat> valid;
  for (const cv::Mat& p : patches)
    if (!p.empty()) valid.push_back(p);
  if (valid.size() < 2) return;
  cv::Mat mean = cv::Mat::zeros(valid[0].size(), CV_64F);
  for (const cv::Mat& p : valid) mean += p;
  mean -= cv::mean(mean)[0];
  const double norm = cv::norm(mean);
  if (norm < 1e-9) return;
  mean /= norm;
  std::vector<double> distances;
  for (const cv::Mat& p : valid) distances.push_back(1.0 - p.dot(mean));
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  c->appearance_spread = distances[distances.size() / 2];
  c->appearance_samples = int(valid.size());
}

}  // namespace

LabelCheck CheckLabels(const Recording& rec, const std::vector<LabelRow>& labels, int landmark,
                       const LabelCheckOptions& o) {
  o.Check();
  LabelCheck c;
  c.landmark = landmark;
  std::map<long, const FrameRecord*> frame_of;
  for (const FrameRecord& f : rec.frames) frame_of[f.frame] = &f;
  std::vector<Eigen::Vector2d> positions;
  std::vector<const LabelRow*> rows;
  bool truth = true, odometry = true;
  for (const FrameRecord& f : rec.frames) {
    truth = truth && f.truth.has_value();
    odometry = odometry && f.odom.has_value();
  }
  for (const LabelRow& l : labels) {
    if (l.landmark != landmark) continue;
    ++c.labels;
    rows.push_back(&l);
    const auto it = frame_of.find(l.frame);
    if (it == frame_of.end()) continue;
    if (truth) positions.emplace_back(it->second->truth->x, it->second->truth->y);
    else if (odometry) positions.emplace_back(it->second->odom->x, it->second->odom->y);
  }
  std::string area;
  if ((truth || odometry) && c.labels > 0) {
    Lawn lawn;
    if (truth) {
      lawn = ReadLawn(rec);
    } else {  // odometry only: the hull of the odometry positions
      std::vector<Eigen::Vector2d> all;
      for (const FrameRecord& f : rec.frames) all.emplace_back(f.odom->x, f.odom->y);
      lawn.polygon = ConvexHull(all);
      lawn.source = "convex hull of the odometry positions";
    }
    if (lawn.polygon.size() >= 3) {
      const CoverageReport r = ComputeCoverage(lawn, positions);
      c.area_share = r.share;
      c.area_m2 = r.covered_m2;
      char buf[160];
      std::snprintf(buf, sizeof buf, ", labelled from %.1f m2 (%.0f %% of the lawn within 0.5 m)", r.covered_m2,
                    100 * r.share);
      area = buf;
    }
  }
  MeasureAppearanceSpread(rec, rows, o.spread_samples, &c);
  if (c.appearance_spread >= 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, ", appearance spread %.2f (1 - NCC to the mean view, %d views)",
                  c.appearance_spread, c.appearance_samples);
    area += buf;
  }
  const std::string reason = std::to_string(c.labels) + " labels" + area;
  if (c.labels == 0)
    c.verdict = Verdict::Unusable(reason, "its anchor is never known while the region is in the image: check "
                                          "anchors.csv, or define a region nearer the tag");
  else if (c.labels < o.min_labels)
    c.verdict = Verdict::Weak(reason + " (fewer than " + std::to_string(o.min_labels) + ")",
                              "drive the mapping run past the tag more often, or define a region seen with it more");
  else if (c.area_share >= 0 && c.area_share < o.min_area_share)
    c.verdict = Verdict::Weak(reason + " (below " + std::to_string(int(std::lround(100 * o.min_area_share))) + " %" + " of the lawn)",
                              "drive past the tag from more places, so that the landmark is seen from more of the garden");
  else
    c.verdict = Verdict::Ok(reason);
  return c;
}

Verdict TrainVerdict(long frames, double recall, double precision) {
  char reason[160];
  std::snprintf(reason, sizeof reason, "held-out recall %.0f %%, precision %.0f %% on %ld labelled frames", 100 * recall,
                100 * precision, frames);
  const std::string more = "label more frames (drive past the tag more often), or define a more distinctive region";
  if (frames == 0) return Verdict::Unusable("no labelled frame was held out", more);
  if (recall < 0.3) return Verdict::Unusable(reason, more);
  if (recall < 0.8 || precision < 0.9) return Verdict::Weak(reason, more);
  return Verdict::Ok(reason);
}

}  // namespace slowmark
