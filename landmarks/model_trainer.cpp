#include "landmarks/model_trainer.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "core/image_crop.h"
#include "core/options.h"
#include "core/parallel_for.h"
#include "core/progress.h"
#include "landmarks/box_refinement.h"
#include "landmarks/feature_pyramid.h"
#include "landmarks/row_prior.h"
#include "landmarks/window_search.h"

namespace slowmark::detector {
namespace {

struct TrainSet {
  std::vector<float> x;
  std::vector<int> y;
  void Add(const std::vector<float>& f, int label) {
    x.insert(x.end(), f.begin(), f.end());
    y.push_back(label);
  }
};

class ModelTrainer {
 public:
  // frames: the labelled frames to train on and hold out from (every validation_every-th);
  // more_held_out: further labelled frames, only for calibrating the threshold.
  ModelTrainer(const Recording& rec, const DetectorOptions& o, LandmarkModel model, std::vector<std::pair<size_t, Box>> frames,
               std::vector<std::pair<size_t, Box>> more_held_out, const AnchorBoards& boards)
      : rec_(rec), o_(o), m_(std::move(model)), frames_(std::move(frames)), more_held_out_(std::move(more_held_out)),
        boards_(boards) {
    wrap_ = rec.info.camera.type == CameraModelType::kPanorama;
    pano_width_ = wrap_ ? rec.info.camera.width : 0.0;
    dims_ = m_.cells_w * m_.cells_h * CellDims(o_);
  }

  LandmarkModel Train() {
    FitPrior();
    SplitFrames();
    CollectInitial();
    Fit();
    for (int round = 0; round < o_.mining.hard_rounds; ++round) {
      MineHard(round);
      Fit();
    }
    Calibrate();
    return m_;
  }

 private:
  std::vector<double> Scales(double image_height) const { return ScalesFor({m_}, o_, int(image_height)); }

  // A training frame as the detector will see it: with the anchor boards hidden.
  cv::Mat Load(size_t index) const {
    cv::Mat image = rec_.LoadImage(index);
    boards_.Hide(index, &image);
    return image;
  }

  Pyramid PyramidOf(const cv::Mat& image, LevelSet set = LevelSet::kTraining) const {
    Pyramid p;
    MakePyramid(image, Scales(image.rows), o_, wrap_, {&m_}, set, p);
    return p;
  }

  // The scale of the level set with stretch k closest to a template height h (px); 0 when
  // none is within a step (stretch_scale_every steps for k > 1).
  double ScaleFor(double h, int image_rows, double k) const {
    double best = 0, best_err = 1e30;
    for (double s : Scales(image_rows)) {
      const auto ks = StretchesAt(s, o_, LevelSet::kTraining);
      if (std::find(ks.begin(), ks.end(), k) == ks.end()) continue;
      const double err = std::abs(std::log(m_.cells_h * o_.pyramid.cell * s / h));
      if (err < best_err) {
        best_err = err;
        best = s;
      }
    }
    return best_err <= std::log(o_.pyramid.scale_step) * (k > 1 ? o_.pyramid.stretch_scale_every : 1) ? best : 0.0;
  }

  void SplitFrames() {
    for (size_t k = 0; k < frames_.size(); ++k)
      (int(k % size_t(o_.calibration.validation_every)) == o_.calibration.validation_every - 1 ? validation_ : train_).push_back(frames_[k]);
    if (train_.empty()) std::swap(train_, validation_);
  }

  // The stretch (of the options) closest to the one that gives `box` the template's aspect.
  double StretchFor(const Box& box) const {
    const double want = (double(m_.cells_w) / m_.cells_h) / (box.w / box.h);
    double best = 1, best_err = 1e30;
    for (double k : o_.pyramid.stretch)
      if (std::abs(std::log(k / want)) < best_err) {
        best_err = std::abs(std::log(k / want));
        best = k;
      }
    return best;
  }

  // The window closest to `box` at the level (of the training level set) closest to its
  // height, computed on the rows around the box only (nullopt when none fits).
  std::optional<std::vector<float>> Positive(const cv::Mat& image, const Box& box) const {
    const double k = StretchFor(box);
    const double s = ScaleFor(box.h, image.rows, k);
    if (!(s > 0)) return std::nullopt;
    const double pad = (2 + m_.cells_h) * o_.pyramid.cell * s;
    const int y0 = std::max(0, int(std::floor(box.CenterY() - pad)));
    const int y1 = std::min(image.rows, int(std::ceil(box.CenterY() + pad)));
    Level level;
    MakeLevels(image, s, {k}, o_, wrap_, m_.cells_w, &level, y0, y1);
    const double cx = box.CenterX() / level.cell_x - 0.5 * m_.cells_w;
    const double cy = (box.CenterY() - level.y0) / level.cell_y - 0.5 * m_.cells_h;
    int c = int(std::lround(cx)), r = int(std::lround(cy));
    if (r < 0 || r + m_.cells_h > level.rows()) return std::nullopt;
    if (wrap_) {
      c = WrapIndex(c, level.cols());
    } else if (c < 0 || c + m_.cells_w > level.cols()) {
      return std::nullopt;
    }
    return Window(m_, level, r, c);
  }

  // A copy of the frame with part of the label hidden, as a tree trunk in front of it (a
  // vertical band, 20-45 % of the label's width) or furniture or a bush below (its lower
  // 25-50 %), behind a patch of the same rows taken 1.5-4 template widths to one side: the
  // scene's own texture (occluded_positives). `box` is the template's box (with context).
  cv::Mat Occluded(const cv::Mat& image, const Box& box, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u(0, 1);
    const Box label = WithoutContext(m_, box, 0);
    double x0, x1, y0, y1;
    if (rng() % 2 == 0) {
      const double w = (0.2 + 0.25 * u(rng)) * label.w;
      x0 = label.x - 0.5 * w + u(rng) * label.w;
      x1 = x0 + w;
      y0 = box.y - 0.5 * box.h;
      y1 = box.y + 1.5 * box.h;
    } else {
      const double h = (0.25 + 0.25 * u(rng)) * label.h;
      x0 = box.x - 0.25 * box.w;
      x1 = box.x + 1.25 * box.w;
      y0 = label.y + label.h - h;
      y1 = box.y + box.h + 0.5 * h;
    }
    const int r0 = std::clamp(int(std::floor(y0)), 0, image.rows), r1 = std::clamp(int(std::ceil(y1)), 0, image.rows);
    const int c0 = int(std::floor(x0)), c1 = std::max(c0 + 1, int(std::ceil(x1)));
    const int shift = int(std::lround((u(rng) < 0.5 ? -1 : 1) * (1.5 + 2.5 * u(rng)) * box.w));
    cv::Mat out = image.clone();
    if (r1 <= r0) return out;
    const cv::Mat patch = CropWrapped(image, c0 + shift, r0, c1 - c0, r1 - r0, wrap_);
    for (int c = c0; c < c1; ++c) {
      const int at = wrap_ ? WrapIndex(c, image.cols) : c;
      if (at >= 0 && at < image.cols) patch.col(c - c0).copyTo(out(cv::Range(r0, r1), cv::Range(at, at + 1)));
    }
    return out;
  }

  // Fits the row prior (centre row = a + b·height) to the labels, robustly.
  void FitPrior() {
    std::vector<Box> boxes;
    for (const auto& f : frames_) boxes.push_back(f.second);
    const RowPrior prior = FitRowPrior(boxes, o_.row_prior.min_tolerance);
    m_.prior_a = prior.a;
    m_.prior_b = prior.b;
    m_.prior_tolerance = prior.tolerance;
  }

  bool ReachesBelowCamera() const { return LabelReachesBelowCamera(m_.prior_b, m_.context); }

  bool FitsPrior(const Box& box) const {
    const auto [lo, hi] = CentreRange(m_, box.h, o_, 0);
    return box.CenterY() >= lo && box.CenterY() <= hi;
  }

  // The frame shrunk by a (area averaging: a far view), the box with it.
  static cv::Mat Shrunk(const cv::Mat& image, const Box& box, double a, Box* shrunk) {
    cv::Mat small;
    cv::resize(image, small, cv::Size(), a, a, cv::INTER_AREA);
    const double fx = double(small.cols) / image.cols, fy = double(small.rows) / image.rows;
    *shrunk = {box.x * fx, box.y * fy, box.w * fx, box.h * fy};
    return small;
  }

  // A training frame's positives: the label's window; the same in the frame compressed
  // horizontally by each stretch (oblique views) and shrunk by each augment scale (far views);
  // and in occluded copies (ReachesBelowCamera), each also shrunk by one of the augment scales.
  void AddPositives(const cv::Mat& image, const Box& box, size_t index, TrainSet* set) const {
    auto add = [&](const cv::Mat& im, const Box& b) {
      if (auto f = Positive(im, b)) set->Add(*f, 1);
    };
    add(image, box);
    for (double st : o_.pyramid.stretch) {
      if (!(st > 1)) continue;
      cv::Mat narrow;
      cv::resize(image, narrow, cv::Size(int(std::lround(image.cols / st)), image.rows), 0, 0, cv::INTER_AREA);
      const double fx = double(narrow.cols) / image.cols;
      add(narrow, {box.x * fx, box.y, box.w * fx, box.h});
    }
    Box shrunk;
    for (double a : o_.positives.augment_scales) add(Shrunk(image, box, a, &shrunk), shrunk);
    for (int n = 0; n < (ReachesBelowCamera() ? o_.positives.occluded : 0); ++n) {
      std::mt19937_64 rng(o_.random_seed * 104729 + index * 31 + size_t(n));
      const cv::Mat occluded = Occluded(image, box, rng);
      add(occluded, box);
      if (!o_.positives.augment_scales.empty())
        add(Shrunk(occluded, box, o_.positives.augment_scales[rng() % o_.positives.augment_scales.size()], &shrunk), shrunk);
    }
  }

  void CollectInitial() {
    std::vector<TrainSet> per_frame(train_.size());
    Progress progress(Name() + ": positives", long(train_.size()), ProgressFor());
    ParallelFor(int(train_.size()), o_.threads, [&](int k) {
      const auto& [index, box] = train_[size_t(k)];
      const cv::Mat image = Load(index);
      const Pyramid p = PyramidOf(image);
      if (FitsPrior(box)) AddPositives(image, box, index, &per_frame[size_t(k)]);
      std::mt19937_64 rng(o_.random_seed * 7919 + index);
      for (int n = 0, tries = 0; !p.levels.empty() && n < o_.mining.random_negatives && tries < 50 * o_.mining.random_negatives;
           ++tries) {
        const Level& level = p.levels[rng() % p.levels.size()];
        if (!ModelUsesScale(m_, level.scale, o_)) continue;
        const auto [r0, r1] = WindowRows(m_, level, o_, image.rows);
        const int cols = wrap_ ? level.cols() : level.cols() - m_.cells_w + 1;
        if (r1 <= r0 || cols <= 0) continue;
        const int r = r0 + int(rng() % unsigned(r1 - r0)), c = int(rng() % unsigned(cols));
        if (IoU(WindowBox(m_, level, r, c, pano_width_), box, pano_width_) >= o_.mining.negative_iou) continue;
        per_frame[size_t(k)].Add(Window(m_, level, r, c), -1);
        ++n;
      }
      progress.Advance();
    });
    for (const TrainSet& t : per_frame) {
      set_.x.insert(set_.x.end(), t.x.begin(), t.x.end());
      set_.y.insert(set_.y.end(), t.y.begin(), t.y.end());
    }
    m_.positives = std::count(set_.y.begin(), set_.y.end(), 1);
    if (m_.positives < 3)
      throw Error("landmark " + std::to_string(m_.id) + ": only " + std::to_string(m_.positives) +
                  " positive windows fit the image (labels too close to the image border?)");
  }

  void Fit() {
    LinearSvmOptions svm = o_.svm;
    svm.random_seed = o_.random_seed;
    const LinearSvm s = TrainLinearSvm(set_.x, dims_, set_.y, svm);
    m_.weights = s.w;
    m_.bias = s.b;
    m_.negatives = long(set_.y.size()) - m_.positives;
  }

  void MineHard(int round) {
    std::vector<size_t> order(train_.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::mt19937_64 rng(o_.random_seed + 101 * (round + 1));
    std::shuffle(order.begin(), order.end(), rng);
    order.resize(std::min(order.size(), size_t(o_.mining.frames)));
    std::vector<TrainSet> per_frame(order.size());
    Progress progress(Name() + ": hard negatives " + std::to_string(round + 1),
                      long(order.size()), ProgressFor());
    ParallelFor(int(order.size()), o_.threads, [&](int k) {
      const auto& [index, box] = train_[order[size_t(k)]];
      // Odd rounds with the boards shown (options.anchor_boards.mine_shown): the board itself is
      // a negative, for `slowmark map`, which searches the mapping run as recorded.
      const bool shown = o_.anchor_boards.mine_shown && round % 2 == 1;
      const cv::Mat image = shown ? rec_.LoadImage(index) : Load(index);
      const Pyramid p = PyramidOf(image);
      struct Hit {
        float score;
        const Level* level;
        int r, c;
        Box box;
      };
      std::vector<Hit> hits;
      for (const Level& level : p.levels) {
        if (!ModelUsesScale(m_, level.scale, o_)) continue;
        Scan(m_, level, wrap_, o_, image.rows, [&](int r, int c, float s) {
          if (s > -1.0f) hits.push_back({s, &level, r, c, {}});
        });
      }
      std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.score > b.score; });
      std::vector<Box> chosen;
      for (Hit& h : hits) {
        if (int(chosen.size()) >= o_.mining.hard_per_frame) break;
        h.box = WindowBox(m_, *h.level, h.r, h.c, pano_width_);
        if (IoU(h.box, box, pano_width_) >= o_.mining.negative_iou) continue;
        bool near = false;
        for (const Box& b : chosen) near = near || IoU(b, h.box, pano_width_) > 0.5;
        if (near) continue;
        chosen.push_back(h.box);
        per_frame[size_t(k)].Add(Window(m_, *h.level, h.r, h.c), -1);
      }
      progress.Advance();
    });
    for (const TrainSet& t : per_frame) {
      set_.x.insert(set_.x.end(), t.x.begin(), t.x.end());
      set_.y.insert(set_.y.end(), t.y.begin(), t.y.end());
    }
  }

  void Calibrate() {
    // Held-out frames; the trained-on ones only when there are none (fewer than validation_every).
    std::vector<std::pair<size_t, Box>> frames = validation_;
    frames.insert(frames.end(), more_held_out_.begin(), more_held_out_.end());
    if (frames.empty()) frames = train_;
    std::vector<double> best_score(frames.size()), false_score(frames.size());
    std::vector<char> correct(frames.size());
    Progress progress(Name() + ": calibration", long(frames.size()), ProgressFor());
    ParallelFor(int(frames.size()), o_.threads, [&](int k) {
      const auto& [index, box] = frames[size_t(k)];
      const cv::Mat image = Load(index);
      const Pyramid p = PyramidOf(image, LevelSet::kSearch);
      const Best best = BestWindow(m_, p, o_, pano_width_, image.rows);
      const Best wrong = BestWindow(m_, p, o_, pano_width_, image.rows, &box);
      best_score[size_t(k)] = best.score;
      correct[size_t(k)] = best.found && Matches(RefineBox(m_, image, best, o_, pano_width_), box);
      false_score[size_t(k)] = wrong.found ? wrong.score : -1e30;
      progress.Advance();
    });
    std::vector<double> sorted = false_score;
    std::sort(sorted.begin(), sorted.end());
    const size_t q = std::min(sorted.size() - 1, size_t(std::floor(o_.calibration.threshold_quantile * double(sorted.size() - 1) + 0.5)));
    m_.threshold = sorted[q];
    long accepted = 0, accepted_correct = 0;
    for (size_t k = 0; k < frames.size(); ++k) {
      if (best_score[k] < m_.threshold) continue;
      ++accepted;
      accepted_correct += correct[k];
    }
    m_.validation_frames = long(frames.size());
    m_.validation_recall = double(accepted_correct) / double(frames.size());
    m_.validation_precision = accepted ? double(accepted_correct) / double(accepted) : 0.0;
    // The selection score's unit: how far the false windows' quantile lies above their median.
    const double spread = std::max(1e-6, m_.threshold - sorted[sorted.size() / 2]);
    std::vector<double> margins;
    for (size_t k = 0; k < frames.size(); ++k) margins.push_back(Margin(best_score[k], correct[k], spread));
    FarValidation(frames, spread, &margins);
    long far_correct = 0;
    double sum = 0;
    for (double v : margins) far_correct += v >= 0, sum += v;
    m_.far_recall = double(far_correct) / double(margins.size());
    m_.far_score = sum / double(margins.size());
  }

  // A validation sample's margin: (score - threshold) / spread, clamped to [-1, 1], for a best box
  // that meets the label; -1 for one that misses it.
  double Margin(double score, bool correct, double spread) const {
    return correct ? std::clamp((score - m_.threshold) / spread, -1.0, 1.0) : -1.0;
  }

  // A template box matches a label (both with context) when the boxes without it meet at IoU >= 0.5.
  bool Matches(const Box& found, const Box& label) const {
    return IoU(WithoutContext(m_, found, pano_width_), WithoutContext(m_, label, pano_width_), pano_width_) >= 0.5;
  }

  // A far view of the frame: scaled by a (area averaging, as the augmented positives) about the
  // row prior's horizon row (a box of height 0), so that a box's centre row still follows the
  // prior, in a canvas of the frame's height (rows beyond the copy repeat its edge rows); the
  // box scaled with it.
  cv::Mat FarCopy(const cv::Mat& image, double a, const Box& box, Box* scaled) const {
    cv::Mat small, canvas;
    cv::resize(image, small, cv::Size(), a, a, cv::INTER_AREA);
    const double fx = double(small.cols) / image.cols, fy = double(small.rows) / image.rows;
    const int top = std::clamp(int(std::lround(m_.prior_a * (1 - fy))), 0, image.rows - small.rows);
    cv::copyMakeBorder(small, canvas, top, image.rows - small.rows - top, 0, 0, cv::BORDER_REPLICATE);
    *scaled = {box.x * fx, box.y * fy + top, box.w * fx, box.h * fy};
    return canvas;
  }

  // Appends the margins of the frames' far copies at far_validation_scales.
  void FarValidation(const std::vector<std::pair<size_t, Box>>& frames, double spread,
                     std::vector<double>* margins) const {
    if (o_.context.far_validation_scales.empty()) return;
    const size_t n = o_.context.far_validation_scales.size();
    std::vector<double> far(frames.size() * n, -1.0);
    Progress progress(Name() + ": far validation", long(frames.size()), ProgressFor());
    ParallelFor(int(frames.size()), o_.threads, [&](int k) {
      const auto& [index, box] = frames[size_t(k)];
      const cv::Mat image = Load(index);
      for (size_t i = 0; i < n; ++i) {
        Box sbox;
        const cv::Mat small = FarCopy(image, o_.context.far_validation_scales[i], box, &sbox);
        Pyramid p;
        MakePyramid(small, ScalesFor({m_}, o_, small.rows), o_, wrap_, {&m_}, LevelSet::kSearch, p);
        const double width = wrap_ ? small.cols : 0.0;
        const Best best = BestWindow(m_, p, o_, width, small.rows);
        if (!best.found) continue;
        const Box b = RefineBox(m_, small, best, o_, width);
        const bool ok = IoU(WithoutContext(m_, b, width), WithoutContext(m_, sbox, width), width) >= 0.5;
        far[size_t(k) * n + i] = Margin(best.score, ok, spread);
      }
      progress.Advance();
    });
    margins->insert(margins->end(), far.begin(), far.end());
  }

  std::string Name() const {
    std::string name = "train landmark " + std::to_string(m_.id);
    if (o_.context.factors.size() > 1) {
      name += " (context " + FormatNumber(m_.context);
      if (m_.context_width != m_.context) name += " x " + FormatNumber(m_.context_width) + " wide";
      name += ")";
    }
    return name;
  }

  ProgressOptions ProgressFor() const { return DefaultProgressOptions(); }

  const Recording& rec_;
  const DetectorOptions& o_;
  LandmarkModel m_;
  std::vector<std::pair<size_t, Box>> frames_, more_held_out_, train_, validation_;
  const AnchorBoards& boards_;
  bool wrap_ = false;
  double pano_width_ = 0;
  int dims_ = 0;
  TrainSet set_;
};

}  // namespace

LandmarkModel TrainLandmarkModel(const Recording& recording, const DetectorOptions& options, LandmarkModel model,
                                 std::vector<std::pair<size_t, Box>> frames,
                                 std::vector<std::pair<size_t, Box>> more_held_out, const AnchorBoards& boards) {
  ModelTrainer trainer(recording, options, std::move(model), std::move(frames), std::move(more_held_out), boards);
  return trainer.Train();
}

}  // namespace slowmark::detector
