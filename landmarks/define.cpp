#include "landmarks/define.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "core/parallel_for.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/image_crop.h"
#include "core/limits.h"
#include "core/options.h"
#include "landmarks/landmark_check.h"
#include "landmarks/landmark_region.h"

namespace slowmark {
namespace {

bool IsPanorama(const Recording& r) { return r.info.camera.type == CameraModelType::kPanorama; }
double PanoramaWidth(const Recording& r) { return IsPanorama(r) ? r.info.camera.width : 0.0; }

std::vector<AnchorRow> RowsOf(const DefineContext& c) {
  SLOWMARK_CHECK(c.recording && c.anchors) << "DefineContext needs a recording and anchors";
  std::vector<AnchorRow> rows;
  std::set<int> ids;
  for (const AnchorRow& a : *c.anchors) {
    ids.insert(a.id);
    if (a.id == c.anchor) rows.push_back(a);
  }
  if (rows.empty()) {
    std::string known;
    for (int id : ids) known += (known.empty() ? "" : ", ") + std::to_string(id);
    throw Error("unknown anchor id " + std::to_string(c.anchor) + ": anchors.csv has no row for it (anchor ids: " +
                (known.empty() ? "none" : known) + ")");
  }
  return rows;
}

double InImageFraction(const LandmarkSpec& spec, const std::vector<AnchorRow>& rows, const Recording& rec) {
  const CameraModel& cam = rec.info.camera;
  const AnchorCorners corners(rows);
  long inside = 0;
  for (const AnchorRow& a : rows) {
    const std::optional<Box> box = LandmarkBoxInFrame(spec, a, corners, cam);
    inside += box && BoxInImage(*box, cam.width, cam.height, IsPanorama(rec));
  }
  return double(inside) / double(rows.size());
}

void RequireSomewhereInImage(const LandmarkSpec& spec, const std::vector<AnchorRow>& rows, const DefineContext& c) {
  if (InImageFraction(spec, rows, *c.recording) > 0) return;
  std::ostringstream s;
  s << "the landmark region (offset " << spec.offset_x << ", " << spec.offset_y << ", size " << spec.width << " x "
    << spec.height << " anchor boxes) falls outside the image in every one of the " << rows.size()
    << " frames where anchor " << c.anchor << " is known";
  throw Error(s.str());
}

// True when a region (centre offset, size, anchor units) overlaps the anchor's own box.
bool OverlapsAnchor(double ox, double oy, double w, double h) {
  return std::abs(ox) < 0.5 * (1 + w) && std::abs(oy) < 0.5 * (1 + h);
}

LandmarkSpec Named(LandmarkSpec s, const DefineContext& c, const std::string& mode, int n) {
  s.id = c.id;
  s.anchor = c.anchor;
  s.mode = mode;
  s.name = c.name.empty() ? mode + " " + std::to_string(n) + " of anchor " + std::to_string(c.anchor) : c.name;
  if (!c.name.empty() && n > 0) s.name += " " + std::to_string(n);
  return s;
}


// The anchor's box in frame `frame` (a frame id); Error when the recording lacks the frame
// or the anchor is not known there.
const AnchorRow& AnchorRowIn(const DefineContext& c, const std::vector<AnchorRow>& rows, long frame) {
  if (!c.recording->HasFrame(frame)) throw Error(FrameNotInRecording(frame, *c.recording));
  const auto row = std::find_if(rows.begin(), rows.end(), [frame](const AnchorRow& a) { return a.frame == frame; });
  if (row == rows.end())
    throw Error("anchor " + std::to_string(c.anchor) + " is not known in frame " + std::to_string(frame) +
                " (it is in " + std::to_string(rows.size()) + " frames, the first " + std::to_string(rows.front().frame) + ")");
  return *row;
}

// Median (the mean of the middle two for an even count).
double MedianOf(std::vector<double> v) {
  SLOWMARK_CHECK(!v.empty()) << "median of nothing";
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + m));
}

}  // namespace

void RandomRegionOptions::Check() const {
  CheckOption(count >= 1, "RandomRegionOptions", "count", "must be >= 1", count);
  CheckOption(min_size > 0 && max_size >= min_size, "RandomRegionOptions", "max_size",
              "must be >= min_size > 0", max_size);
  CheckOption(count <= 10000, "RandomRegionOptions", "count", "must be <= 10000", count);
  CheckOption(max_size <= kMaxAnchorUnits, "RandomRegionOptions", "max_size", "must be <= 1000 anchor-box units",
              max_size);
  CheckOption(max_offset > 0 && max_offset <= kMaxAnchorUnits, "RandomRegionOptions", "max_offset",
              "must be in (0, 1000] anchor-box units", max_offset);
  CheckOption(min_in_image >= 0 && min_in_image <= 1, "RandomRegionOptions", "min_in_image", "must be in [0, 1]",
              min_in_image);
}

void AutoRegionOptions::Check() const {
  CheckOption(!candidate_sizes.empty(), "AutoRegionOptions", "candidate_sizes", "must not be empty", 0);
  for (double s : candidate_sizes)
    CheckOption(s > 0 && s <= kMaxAnchorUnits, "AutoRegionOptions", "candidate_sizes",
                "must be in (0, 1000] anchor-box units", s);
  CheckOption(max_offset > 0 && max_offset <= kMaxAnchorUnits, "AutoRegionOptions", "max_offset",
              "must be in (0, 1000] anchor-box units", max_offset);
  CheckOption(offset_step > 0 && offset_step <= max_offset, "AutoRegionOptions", "offset_step",
              "must be in (0, max_offset]", offset_step);
  CheckOption(sample_frames >= 1 && sample_frames <= kMaxFrames, "AutoRegionOptions", "sample_frames",
              "must be 1..1000000", sample_frames);
  CheckOption(min_contrast >= 0, "AutoRegionOptions", "min_contrast", "must be >= 0", min_contrast);
  CheckOption(checked_candidates >= 1 && checked_candidates <= 10000, "AutoRegionOptions", "checked_candidates",
              "must be 1..10000", checked_candidates);
  CheckOption(ok_candidates >= 1 && ok_candidates <= checked_candidates, "AutoRegionOptions", "ok_candidates",
              "must be 1..checked_candidates", ok_candidates);
  CheckOption(min_in_image >= 0 && min_in_image <= 1, "AutoRegionOptions", "min_in_image", "must be in [0, 1]",
              min_in_image);
  CheckOption(min_box_px >= 0, "AutoRegionOptions", "min_box_px", "must be >= 0", min_box_px);
}

LandmarkSpec DefineFromBox(const DefineContext& c, long frame, const Box& box) {
  return DefineFromBoxes(c, {{frame, box}});
}

namespace {

// One drawn box as (offset x, offset y, log width, log height): on the tag's wall fitted in its
// frame (tag sides) when `wall` is given, else in the anchor box's units.
std::array<double, 4> MeasureDrawnBox(const DefineContext& c, const Box& anchor_box, const Box& box,
                                      const std::optional<TagWall>& wall) {
  if (wall) {
    const std::array<double, 4> r = *WallRegionOfBox(c.recording->info.camera, *wall, box);
    return {r[0], r[1], std::log(r[2]), std::log(r[3])};
  }
  const LandmarkSpec one = SpecFromBoxes(anchor_box, box, PanoramaWidth(*c.recording));
  return {one.offset_x, one.offset_y, std::log(one.width), std::log(one.height)};
}

// The tag's wall in every drawn frame, or nothing when one frame lacks the corners (or the
// context asks for box units) or a drawn box's edges miss its wall.
std::vector<std::optional<TagWall>> DrawnWalls(const DefineContext& c, const std::vector<AnchorRow>& rows,
                                               const std::vector<DrawnBox>& drawn) {
  const CameraModel& camera = c.recording->info.camera;
  std::vector<std::optional<TagWall>> walls;
  for (const DrawnBox& d : drawn) {
    const AnchorRow& row = AnchorRowIn(c, rows, d.frame);
    std::optional<TagWall> wall = c.wall_geometry && row.corners ? FitWall(camera, *row.corners) : std::nullopt;
    if (!wall || !WallRegionOfBox(camera, *wall, d.box)) return std::vector<std::optional<TagWall>>(drawn.size());
    walls.push_back(wall);
  }
  return walls;
}

}  // namespace

LandmarkSpec DefineFromBoxes(const DefineContext& c, const std::vector<DrawnBox>& drawn) {
  if (drawn.empty()) throw UsageError("--box: at least one box (with its --frame) is needed");
  const double limit = kMaxImageWidths * c.recording->info.camera.width;  // px
  for (const DrawnBox& d : drawn) {
    const Box& b = d.box;
    if (!(std::abs(b.x) <= limit && std::abs(b.y) <= limit && b.w <= limit && b.h <= limit))
      throw UsageError("--box: " + FormatNumber(b.x) + "," + FormatNumber(b.y) + "," + FormatNumber(b.w) + "," +
                       FormatNumber(b.h) + " is out of range: x, y, w and h must be finite and within " +
                       FormatNumber(kMaxImageWidths) + " image widths (" + FormatNumber(limit) + " px)");
    if (b.w <= 0 || b.h <= 0) throw UsageError("--box: width and height must be > 0 px");
  }
  const std::vector<AnchorRow> rows = RowsOf(c);
  const std::vector<std::optional<TagWall>> walls = DrawnWalls(c, rows, drawn);
  std::vector<double> m[4];  // offset x, offset y, log width, log height of each box
  nlohmann::json frames = nlohmann::json::array(), boxes = nlohmann::json::array(), anchor_boxes = nlohmann::json::array();
  for (size_t i = 0; i < drawn.size(); ++i) {
    const Box& anchor_box = AnchorRowIn(c, rows, drawn[i].frame).box;
    const std::array<double, 4> one = MeasureDrawnBox(c, anchor_box, drawn[i].box, walls[i]);
    for (int k = 0; k < 4; ++k) m[k].push_back(one[size_t(k)]);
    frames.push_back(drawn[i].frame);
    boxes.push_back({drawn[i].box.x, drawn[i].box.y, drawn[i].box.w, drawn[i].box.h});
    anchor_boxes.push_back({anchor_box.x, anchor_box.y, anchor_box.w, anchor_box.h});
  }
  double median[4];
  for (int k = 0; k < 4; ++k) median[k] = MedianOf(m[k]);
  LandmarkSpec s;
  s.offset_x = median[0], s.offset_y = median[1], s.width = std::exp(median[2]), s.height = std::exp(median[3]);
  s = Named(s, c, "box", 0);
  s.geometry = walls.front() ? "wall" : "box";
  if (drawn.size() == 1) {
    s.defined = {{"frame", frames[0]}, {"box", boxes[0]}, {"anchor_box", anchor_boxes[0]}};
  } else {
    double offset_spread = 0, size_spread = 0;
    for (size_t i = 0; i < drawn.size(); ++i) {
      offset_spread = std::max({offset_spread, std::abs(m[0][i] - median[0]), std::abs(m[1][i] - median[1])});
      size_spread = std::max({size_spread, std::abs(m[2][i] - median[2]), std::abs(m[3][i] - median[3])});
    }
    s.defined = {{"frames", frames},          {"boxes", boxes},
                 {"anchor_boxes", anchor_boxes}, {"offset_spread", offset_spread},
                 {"size_spread", std::exp(size_spread)}};
  }
  RequireSomewhereInImage(s, rows, c);
  return s;
}

LandmarkSpec DefineFromOffset(const DefineContext& c, const std::string& where, double size) {
  const std::vector<AnchorRow> rows = RowsOf(c);
  if (!(size > 0 && size <= kMaxAnchorUnits))
    throw UsageError("--size: must be in (0, " + FormatNumber(kMaxAnchorUnits) + "] anchor-box units");
  LandmarkSpec s;
  s.width = s.height = size;
  const double d = 0.5 + 0.5 * size;  // adjacent to the anchor's box
  if (where == "above") s.offset_y = -d;
  else if (where == "below") s.offset_y = d;
  else if (where == "left") s.offset_x = -d;
  else if (where == "right") s.offset_x = d;
  else throw UsageError("--offset: must be above, below, left or right (got '" + where + "')");
  s = Named(s, c, "offset", 0);
  if (c.name.empty()) s.name = where + " of anchor " + std::to_string(c.anchor);
  s.defined = {{"offset", where}, {"size", size}};
  RequireSomewhereInImage(s, rows, c);
  return s;
}

std::vector<LandmarkSpec> DefineRandom(const DefineContext& c, const RandomRegionOptions& options) {
  options.Check();
  const std::vector<AnchorRow> rows = RowsOf(c);
  std::mt19937_64 rng(options.random_seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::vector<LandmarkSpec> specs;
  for (int tries = 0; int(specs.size()) < options.count; ++tries) {
    if (tries > 20000)
      throw Error("could not place " + std::to_string(options.count) + " random regions around anchor " +
                  std::to_string(c.anchor) + " that lie in the image in " +
                  std::to_string(int(100 * options.min_in_image)) + " % of its frames (placed " +
                  std::to_string(specs.size()) + ")");
    LandmarkSpec s;
    s.width = options.min_size + (options.max_size - options.min_size) * uni(rng);
    s.height = options.min_size + (options.max_size - options.min_size) * uni(rng);
    const double angle = 2 * kPi * uni(rng), radius = options.max_offset * std::sqrt(uni(rng));
    s.offset_x = radius * std::cos(angle);
    s.offset_y = radius * std::sin(angle);
    if (OverlapsAnchor(s.offset_x, s.offset_y, s.width, s.height)) continue;
    if (InImageFraction(s, rows, *c.recording) < std::max(options.min_in_image, 1e-9)) continue;
    const int n = int(specs.size());
    s = Named(s, c, "random", n);
    if (c.id >= 0) s.id = c.id + n;
    s.defined = {{"seed", options.random_seed}, {"index", n}};
    specs.push_back(s);
  }
  return specs;
}

double Distinctiveness(const cv::Mat& grey, const Box& box, bool panorama, double min_contrast) {
  const int x = int(std::lround(box.x)), y = int(std::lround(box.y));
  const int w = std::max(2, int(std::lround(box.w))), h = std::max(2, int(std::lround(box.h)));
  const cv::Mat patch = CropWrapped(grey, x, y, w, h, panorama);
  cv::Scalar mean, stddev;
  cv::meanStdDev(patch, mean, stddev);
  if (stddev[0] < min_contrast) return 0;
  // The band of rows around the patch, padded by one patch width on each side (wrapped).
  const int y0 = std::max(0, y - h / 2), y1 = std::min(grey.rows, y + h + h / 2);
  if (y1 - y0 < h) return 0;
  const int pad = panorama ? w : 0;
  const cv::Mat band = CropWrapped(grey, -pad, y0, grey.cols + 2 * pad, y1 - y0, panorama);
  const double f = std::min(1.0, 24.0 / std::max(w, h));
  cv::Mat small_band, small_patch;
  cv::resize(band, small_band, cv::Size(), f, f, cv::INTER_AREA);
  cv::resize(patch, small_patch, cv::Size(std::max(2, int(std::lround(w * f))), std::max(2, int(std::lround(h * f)))), 0, 0,
             cv::INTER_AREA);
  if (small_band.rows < small_patch.rows || small_band.cols < small_patch.cols) return 0;
  cv::Mat response;
  cv::matchTemplate(small_band, small_patch, response, cv::TM_CCOEFF_NORMED);
  // Exclude the true position (and its copy past the seam) with half a patch around it.
  const double true_x = (x + pad) * f, true_y = (y - y0) * f;
  const double period = grey.cols * f;
  double best = -1;
  for (int r = 0; r < response.rows; ++r) {
    const float* v = response.ptr<float>(r);
    for (int col = 0; col < response.cols; ++col) {
      double dx = std::abs(col - true_x);
      if (panorama) dx = std::min(dx, std::abs(dx - period));
      if (dx < 0.5 * small_patch.cols && std::abs(r - true_y) < 0.5 * small_patch.rows) continue;
      if (std::isfinite(v[col])) best = std::max(best, double(v[col]));
    }
  }
  return 1.0 - std::max(0.0, best);
}

namespace {
LandmarkSpec AutoSpec(const LandmarkSpec& candidate, const DefineContext& c, double score, int candidates,
                      int sample_frames) {
  LandmarkSpec s = Named(candidate, c, "auto", 0);
  s.defined = {{"criterion", "median over frames of 1 - best NCC elsewhere in the row band, "
                             "the first of the most distinctive whose region check is ok"},
               {"score", score},
               {"candidates", candidates},
               {"sample_frames", sample_frames}};
  return s;
}
}  // namespace

AutoChoice DefineAuto(const DefineContext& c, const AutoRegionOptions& options) {
  options.Check();
  const std::vector<AnchorRow> rows = RowsOf(c);
  const Recording& rec = *c.recording;
  // Candidates around the anchor that never overlap it and are in the image often enough.
  std::vector<LandmarkSpec> candidates;
  const int steps = int(std::floor(options.max_offset / options.offset_step + 1e-9));
  for (double size : options.candidate_sizes)
    for (int iy = -steps; iy <= steps; ++iy)
      for (int ix = -steps; ix <= steps; ++ix) {
        LandmarkSpec s;
        s.width = s.height = size;
        s.offset_x = ix * options.offset_step;
        s.offset_y = iy * options.offset_step;
        if (OverlapsAnchor(s.offset_x, s.offset_y, s.width, s.height)) continue;
        if (InImageFraction(s, rows, rec) < std::max(options.min_in_image, 1e-9)) continue;
        candidates.push_back(s);
      }
  if (candidates.empty())
    throw Error("--auto: no candidate region around anchor " + std::to_string(c.anchor) + " lies in the image in " +
                std::to_string(int(100 * options.min_in_image)) + " % of its frames");
  // Sample frames: detector rows with a large enough anchor, spread evenly over the recording.
  std::vector<AnchorRow> usable;
  for (const AnchorRow& a : rows)
    if (a.source == AnchorSource::kDetector && a.box.h >= options.min_box_px) usable.push_back(a);
  if (usable.empty()) usable = rows;
  std::vector<AnchorRow> samples;
  const int n = std::min<int>(options.sample_frames, int(usable.size()));
  for (int k = 0; k < n; ++k) samples.push_back(usable[size_t((long(k) * long(usable.size())) / n)]);
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < rec.frames.size(); ++i) index_of[rec.frames[i].frame] = i;
  std::vector<cv::Mat> greys(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) cv::cvtColor(rec.LoadImage(index_of.at(samples[k].frame)), greys[k], cv::COLOR_BGR2GRAY);
  std::vector<double> scores(candidates.size(), 0);
  const CameraModel& cam = rec.info.camera;
  ParallelFor(int(candidates.size()), 0, [&](int i) {
    std::vector<double> per_frame;
    for (size_t k = 0; k < samples.size(); ++k) {
      const Box box = LandmarkBox(candidates[size_t(i)], samples[k].box, PanoramaWidth(rec));
      if (!BoxInImage(box, cam.width, cam.height, IsPanorama(rec))) continue;
      per_frame.push_back(Distinctiveness(greys[k], box, IsPanorama(rec), options.min_contrast));
    }
    if (per_frame.empty()) return;
    std::nth_element(per_frame.begin(), per_frame.begin() + long(per_frame.size() / 2), per_frame.end());
    scores[size_t(i)] = per_frame[per_frame.size() / 2];
  });
  // The most distinctive candidates are checked as `define` checks a region
  // (landmark_check.h); the first whose verdict is ok wins, else the best weak one.
  std::vector<size_t> order(candidates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  size_t best = order.front();
  Verdict::Level best_level = Verdict::Level::kUnusable;
  AutoChoice choice;
  choice.candidates = int(candidates.size());
  int ok = 0;
  for (size_t k = 0; k < order.size() && k < size_t(options.checked_candidates); ++k) {
    LandmarkSpec s = candidates[order[k]];
    s.id = 0;
    s.anchor = c.anchor;
    const Verdict::Level level = CheckLandmarkRegion(rec, *c.anchors, s).verdict.level;
    if (int(level) < int(best_level)) {
      best_level = level;
      best = order[k];
    }
    choice.checked.push_back({AutoSpec(candidates[order[k]], c, scores[order[k]], choice.candidates, int(samples.size())),
                              scores[order[k]], level == Verdict::Level::kOk});
    if (level == Verdict::Level::kOk && ++ok >= options.ok_candidates) break;
  }
  for (AutoCandidate& a : choice.checked) a.spec.defined["checked"] = int(choice.checked.size());
  choice.spec = AutoSpec(candidates[best], c, scores[best], choice.candidates, int(samples.size()));
  choice.spec.defined["checked"] = int(choice.checked.size());
  choice.score = scores[best];
  return choice;
}

std::vector<LandmarkSpec> AppendSpecs(std::vector<LandmarkSpec> existing, std::vector<LandmarkSpec> added) {
  std::set<int> ids;
  for (const LandmarkSpec& s : existing) ids.insert(s.id);
  int next = ids.empty() ? 0 : *ids.rbegin() + 1;
  for (LandmarkSpec& s : added) {
    CheckSpecRange(s);
    if (s.id < 0) {
      s.id = next;
    } else if (ids.count(s.id)) {
      throw Error("landmark id " + std::to_string(s.id) + " is already in landmarks.json");
    }
    ids.insert(s.id);
    next = std::max(next, s.id + 1);
    existing.push_back(s);
  }
  return existing;
}

}  // namespace slowmark
