// TrainDetector (landmarks/detector.h): the labels grouped by landmark, one model per landmark
// and candidate context (landmarks/model_trainer.h), the best far validation score kept; and
// TrainReport::BriefReport.
#include "landmarks/detector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "core/options.h"
#include "landmarks/landmark_check.h"
#include "landmarks/model_trainer.h"
#include "landmarks/row_prior.h"
#include "landmarks/window_search.h"

namespace slowmark {

using namespace detector;

namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Labelled frames not taken for training (taken[k] = 0), evenly spread, that bring the
// calibration set (with the held-out validation frames of the n taken) up to calibration_frames.
std::vector<std::pair<size_t, Box>> MoreHeldOut(const std::vector<std::pair<size_t, Box>>& frames,
                                                const std::vector<char>& taken, size_t n, const DetectorOptions& o) {
  std::vector<std::pair<size_t, Box>> rest, out;
  for (size_t k = 0; k < frames.size(); ++k)
    if (!taken[k]) rest.push_back(frames[k]);
  const size_t held = n / size_t(o.calibration.validation_every);
  const size_t want = std::min(rest.size(), size_t(std::max(0, o.calibration.frames - int(held))));
  for (size_t k = 0; k < want; ++k) out.push_back(rest[k * rest.size() / want]);
  return out;
}

}  // namespace

int TemplateCells(std::vector<double> box_areas, const DetectorOptions& options) {
  SLOWMARK_CHECK(!box_areas.empty()) << "no training boxes";
  std::sort(box_areas.begin(), box_areas.end());
  const double q25 = box_areas[box_areas.size() / 4];
  const double cells = std::round(q25 / (options.template_size.cell_px * options.template_size.cell_px));
  return int(std::clamp(cells, double(options.template_size.min_cells), double(options.template_size.max_cells)));
}

namespace {

// One landmark's model with the given context, from its labelled frames (recording index, box).
LandmarkModel TrainLandmark(const Recording& recording, int id, const std::string& name,
                            std::vector<std::pair<size_t, Box>> frames, double context, double context_width,
                            const DetectorOptions& options, const AnchorBoards& boards, long* train_frames) {
  LandmarkModel m;
  m.id = id;
  m.name = name;
  m.context = context;
  m.context_width = context_width;
  std::vector<double> aspects, heights, areas;
  for (auto& f : frames) {
    m.view_w = std::max(m.view_w, f.second.w);
    m.view_h = std::max(m.view_h, f.second.h);
    f.second = WithContext(m, f.second, 0);  // from here on the template's box: the label with its context
    aspects.push_back(f.second.w / f.second.h);
    heights.push_back(f.second.h);
    areas.push_back(f.second.w * f.second.h);
  }
  m.max_box_w = m.view_w;
  const double aspect = Median(aspects);
  const int cells = TemplateCells(areas, options);
  m.cells_h = std::max(options.template_size.min_side, int(std::lround(std::sqrt(cells / aspect))));
  m.cells_w = std::max(options.template_size.min_side, int(std::lround(cells / double(m.cells_h))));
  m.min_box_h = *std::min_element(heights.begin(), heights.end());
  m.max_box_h = *std::max_element(heights.begin(), heights.end());
  // Evenly subsample the labelled frames.
  std::vector<std::pair<size_t, Box>> used;
  const size_t n = std::min(frames.size(), size_t(options.positives.max_frames));
  std::vector<char> taken(frames.size(), 0);
  for (size_t k = 0; k < n; ++k) {
    used.push_back(frames[k * frames.size() / n]);
    taken[k * frames.size() / n] = 1;
  }
  *train_frames = long(used.size() - used.size() / size_t(options.calibration.validation_every));
  return TrainLandmarkModel(recording, options, m, used, MoreHeldOut(frames, taken, n, options), boards);
}

}  // namespace

LandmarkDetector TrainDetector(const Recording& recording, const std::vector<LabelRow>& labels,
                               const std::vector<LandmarkSpec>& specs, const DetectorOptions& options,
                               TrainReport* report, const std::vector<AnchorRow>& anchors) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  if (labels.empty()) throw Error("train: the label set is empty (no labels to learn from)");
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<int, std::vector<std::pair<size_t, Box>>> by_landmark;
  for (const LabelRow& l : labels) {
    const auto it = index_of.find(l.frame);
    if (it == index_of.end())
      throw Error("train: labels name frame " + std::to_string(l.frame) + ", which the recording " +
                  recording.dir.string() + " does not have");
    by_landmark[l.landmark].push_back({it->second, l.box});
  }
  TrainReport r;
  const AnchorBoards boards = options.anchor_boards.hide ? AnchorBoards(recording, labels, specs, anchors, options.anchor_boards)
                                                         : AnchorBoards();
  r.board_frames = boards.FrameCount();
  std::vector<LandmarkModel> models;
  for (const auto& [id, frames] : by_landmark) {
    if (frames.size() < 5)
      throw Error("train: landmark " + std::to_string(id) + " has only " + std::to_string(frames.size()) +
                  " labelled frames (need at least 5)");
    std::string name;
    for (const LandmarkSpec& s : specs)
      if (s.id == id) name = s.name;
    // One model per candidate context; the best far validation score wins (ties: the smaller).
    std::vector<std::pair<double, double>> candidates;  // context, width
    for (size_t c = 0; c < options.context.factors.size(); ++c)
      candidates.push_back({options.context.factors[c], options.context.widths.empty() ? options.context.factors[c] : options.context.widths[c]});
    if (options.context.above_camera > 0) {
      std::vector<Box> boxes;
      for (const auto& f : frames) boxes.push_back(f.second);
      if (!LabelReachesBelowCamera(FitRowPrior(boxes, options.row_prior.min_tolerance).b, 1.0))
        candidates = {{options.context.above_camera, options.context.above_camera}};
    }
    std::optional<LandmarkModel> best;
    long train_frames = 0;
    for (const auto& [context, width] : candidates) {
      LandmarkModel m = TrainLandmark(recording, id, name, frames, context, width, options, boards, &train_frames);
      if (report) r.contexts_tried[id].push_back({context, width, m.far_score});
      if (!best || m.far_score > best->far_score) best = std::move(m);
    }
    models.push_back(std::move(*best));
    r.landmarks.push_back(id);
    r.train_frames.push_back(train_frames);
    r.validation_frames.push_back(models.back().validation_frames);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = r;
  return LandmarkDetector(options, recording.info.camera, std::move(models));
}

std::string TrainReport::BriefReport(const LandmarkDetector& detector) const {
  std::ostringstream out;
  out << std::setprecision(6);
  for (const LandmarkModel& m : detector.models()) {
    out << "landmark " << m.id << ": template " << m.cells_w << "x" << m.cells_h << " cells, " << m.positives
        << " positives, " << m.negatives << " negatives, threshold " << m.threshold << "; validation ("
        << m.validation_frames << " frames): recall " << m.validation_recall << ", precision "
        << m.validation_precision << ", far recall " << m.far_recall << "; context " << m.context;
    if (m.context_width != m.context) out << " (width " << FormatNumber(m.context_width) << ")";
    const auto tried = contexts_tried.find(m.id);
    if (tried != contexts_tried.end() && tried->second.size() >= 2) {  // " (far scores: 1 0.41, 1.25 0.44, ...)"
      out << " (far scores:" << std::setprecision(3);
      for (const ContextTried& c : tried->second) {
        out << " " << c.height;
        if (c.width != c.height) out << "x" << c.width << "w";
        out << " " << c.far_score;
      }
      out << ")" << std::setprecision(6);
    }
    out << "\n";
  }
  for (const LandmarkModel& m : detector.models())
    out << TrainVerdict(m.validation_frames, m.validation_recall, m.validation_precision).Line("train", m.id, m.name)
        << "\n";
  if (board_frames > 0) out << "anchor boards hidden in " << board_frames << " frames\n";
  return out.str();
}

}  // namespace slowmark
