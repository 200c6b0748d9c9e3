// Landmark-SFA ablation with oracle boxes (issue 5): the views are cut at the simulator's truth
// boxes instead of detections, so the SFA networks and regressors are measured apart from the
// detector (an upper bound for the pipeline). For each configuration, every landmark is
// trained on the mapping recording's views and evaluated on the test recording's views; the
// fused error uses weights 1 / validation median, as the pipeline does.
//
//   landmark_sfa_tuning MAPPING TEST LABELS [MIN_BOX_HEIGHT_PX=8] [CONFIGS=regression] [TEST_DETECTIONS]
// CONFIGS "regression": the regression / noise configurations of docs/results/sfa_tuning.md
// (one fixed network each); "capacity": fixed networks with a quadratic or linear top layer,
// with and without per-view brightness / contrast normalization, against the default choice
// among them on the held-out blocks; "lighting": the same plus normalization alone and two
// linear top layers (for tests under another light than the mapping run's).
// "local": views transformed before training and test (local contrast normalization and
// single-scale retinex, Gaussian sigma 4, 8, 16 px on the 120 px view), linear top;
// "local-fine": local contrast with sigma 1 to 4; "local-4": raw, global and local contrast (sigma 2, 4) views, linear top.
// TEST_DETECTIONS (a detections.csv of TEST): the test views are cut at those boxes.
// LABELS (labels.csv) gives each landmark's view box: the largest labelled box, as the
// detector's models have it.
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <map>
#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/recording.h"
#include "core/truth.h"
#include "landmarks/detections.h"
#include "landmarks/labels.h"
#include "localize/landmark_sfa.h"
#include "localize/sequences.h"
#include "sfa/regression.h"
#include "bench/weighted_fusion.h"

namespace {

using namespace slowmark;
using bench::TargetsOf;

// A view transform applied to the mapping and test views before training, outside the library
// ("local" set: single-scale retinex, tried against the library's local contrast normalization).
enum class ViewTransform { kNone, kRetinex };

struct Config {
  std::string name;
  LandmarkSfaOptions options;
  ViewTransform transform = ViewTransform::kNone;
  double sigma = 8;  // px on the 120 px view, the retinex's Gaussian
};

// Single-scale retinex: log(1 + v) - G*log(1 + v), scaled by the view's std to 128 + 40 v.
// A multiplicative light field cancels.
cv::Mat RetinexView(const cv::Mat& view, double sigma) {
  cv::Mat f, blur;
  view.convertTo(f, CV_32F);
  cv::log(f + 1, f);
  cv::GaussianBlur(f, blur, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
  const cv::Mat d = f - blur;
  cv::Scalar m, sd;
  cv::meanStdDev(d, m, sd);
  cv::Mat out;
  d.convertTo(out, CV_8U, 40 / std::max(sd[0], 1e-6), 128 - 40 * m[0] / std::max(sd[0], 1e-6));
  return out;
}

std::vector<ViewStream> Transformed(std::vector<ViewStream> streams, const Config& c) {
  if (c.transform == ViewTransform::kNone) return streams;
  for (ViewStream& s : streams)
    for (cv::Mat& v : s.views) v = RetinexView(v, c.sigma);
  return streams;
}

// One fixed network: the default layers with their own top degree, views as they are (the
// defaults choose among four networks on the held-out blocks: localize/landmark_sfa.h).
LandmarkSfaOptions Fixed(ViewNormalization normalize = ViewNormalization::kNone, int linear_top_layers = 0,
                         double local_sigma = 4) {
  LandmarkSfaOptions o;
  o.top_degrees.clear();
  o.view_normalizations = {normalize};
  o.local_contrast_sigma = local_sigma;
  for (int k = 0; k < linear_top_layers; ++k) o.network.layers[o.network.layers.size() - 1 - size_t(k)].node.degree = 1;
  o.network.threads = 2;
  return o;
}

LandmarkSfaOptions With(int regression_features, int degree, double noise) {
  LandmarkSfaOptions o = Fixed();
  o.regression.resize(1);
  o.regression[0].num_features = regression_features;
  o.regression[0].degree = degree;
  for (auto& l : o.network.layers) l.node.noise_std = noise;
  o.network.threads = 2;
  return o;
}

std::vector<Config> Configs(const std::string& set) {
  LandmarkSfaOptions chosen;  // the defaults: the network chosen on the held-out blocks
  chosen.network.threads = 2;
  if (set == "capacity")
    return {{"fixed: quadratic top (the paper's)", Fixed()},
            {"fixed: linear top", Fixed(ViewNormalization::kNone, 1)},
            {"fixed: normalized views, linear top", Fixed(ViewNormalization::kGlobal, 1)},
            {"chosen on the held-out blocks (default)", chosen}};
  if (set == "local") {
    std::vector<Config> out = {{"fixed: linear top", Fixed(ViewNormalization::kNone, 1)},
                               {"fixed: normalized views, linear top", Fixed(ViewNormalization::kGlobal, 1)}};
    for (double sigma : {4.0, 8.0, 16.0}) {
      out.push_back({"local contrast sigma " + std::to_string(int(sigma)) + ", linear top",
                     Fixed(ViewNormalization::kLocal, 1, sigma)});
      out.push_back({"retinex sigma " + std::to_string(int(sigma)) + ", linear top", Fixed(ViewNormalization::kNone, 1),
                     ViewTransform::kRetinex, sigma});
    }
    LandmarkSfaOptions local_chosen = chosen;
    local_chosen.view_normalizations = {ViewNormalization::kLocal};
    out.push_back({"local contrast sigma 4, chosen on the held-out blocks", local_chosen});
    out.push_back({"chosen on the held-out blocks (default)", chosen});
    return out;
  }
  if (set == "local-4") return {{"fixed: linear top", Fixed(ViewNormalization::kNone, 1)},
                                 {"fixed: normalized views, linear top", Fixed(ViewNormalization::kGlobal, 1)},
                                 {"local contrast sigma 2, linear top", Fixed(ViewNormalization::kLocal, 1, 2)},
                                 {"local contrast sigma 4, linear top", Fixed(ViewNormalization::kLocal, 1, 4)}};
  if (set == "local-fine") {
    std::vector<Config> out;
    for (double sigma : {1.0, 2.0, 3.0, 4.0})
      out.push_back({"local contrast sigma " + std::to_string(sigma).substr(0, 3) + ", linear top",
                     Fixed(ViewNormalization::kLocal, 1, sigma)});
    out.push_back({"local contrast sigma 2, quadratic top", Fixed(ViewNormalization::kLocal, 0, 2)});
    return out;
  }
  if (set == "lighting")
    return {{"fixed: quadratic top (the paper's)", Fixed()},
            {"fixed: normalized views", Fixed(ViewNormalization::kGlobal)},
            {"fixed: linear top", Fixed(ViewNormalization::kNone, 1)},
            {"fixed: normalized views, linear top", Fixed(ViewNormalization::kGlobal, 1)},
            {"fixed: normalized views, top 2 layers linear", Fixed(ViewNormalization::kGlobal, 2)},
            {"chosen on the held-out blocks (default)", chosen}};
  return {{"default (regress 8 deg 2, noise 0.05)", With(8, 2, 0.05)},
          {"regress 16 deg 3, noise 0.05", With(16, 3, 0.05)},
          {"regress 16 deg 3, noise 0.01", With(16, 3, 0.01)},
          {"regress 12 deg 3, noise 0.01", With(12, 3, 0.01)}};
}

std::vector<DetectionRow> OracleRows(const Recording& rec, double min_h) {
  std::vector<DetectionRow> rows;
  for (const TruthRow& t : ReadTruth(rec.dir / "truth.csv"))
    if (t.kind == "landmark" && t.visible && t.box.h >= min_h) rows.push_back({t.frame, t.id, t.box, 1.0});
  return rows;
}

// One stream per landmark id of `rows`, views cut as the pipeline cuts them (landmarks/views.h).
std::vector<ViewStream> Streams(const Recording& rec, const std::vector<DetectionRow>& rows,
                                const std::map<int, std::pair<double, double>>& view_size) {
  std::map<long, std::vector<const DetectionRow*>> by_frame;
  for (const auto& r : rows) by_frame[r.frame].push_back(&r);
  std::map<int, ViewStream> streams;
  ViewOptions vo;
  for (const auto& f : rec.frames) {
    auto it = by_frame.find(f.frame);
    if (it == by_frame.end()) continue;
    const cv::Mat image = cv::imread((rec.dir / f.image).string(), cv::IMREAD_COLOR);
    for (const DetectionRow* r : it->second) {
      if (!view_size.count(r->landmark)) continue;
      ViewStream& s = streams[r->landmark];
      s.landmark = r->landmark;
      std::tie(s.view_w, s.view_h) = view_size.at(r->landmark);
      const bool gap = s.frames.empty() || f.frame - s.frames.back() > 1;
      s.sequences.push_back(s.sequences.empty() ? 0 : s.sequences.back() + (gap ? 1 : 0));
      s.frames.push_back(f.frame);
      s.boxes.push_back(r->box);
      s.scores.push_back(1.0f);
      s.views.push_back(ExtractView(image, r->box, s.view_w, s.view_h, true, vo));
    }
  }
  std::vector<ViewStream> out;
  for (auto& kv : streams) out.push_back(std::move(kv.second));
  return out;
}

// Whether each position (rows of `xy`) lies within `radius` m of a position of `path`.
std::vector<bool> NearPath(const sfa::RowMatrix& xy, const sfa::RowMatrix& path, double radius) {
  std::vector<bool> near(size_t(xy.rows()), false);
  for (long i = 0; i < xy.rows(); ++i)
    near[size_t(i)] = ((path.rowwise() - xy.row(i)).rowwise().squaredNorm().array() <= radius * radius).any();
  return near;
}

double MedianWhere(const Eigen::VectorXd& v, const std::vector<bool>& keep, long* n) {
  std::vector<double> kept;
  for (long i = 0; i < v.size(); ++i)
    if (keep[size_t(i)]) kept.push_back(v(i));
  *n = long(kept.size());
  if (kept.empty()) return NAN;
  return sfa::Median(Eigen::Map<const Eigen::VectorXd>(kept.data(), long(kept.size())));
}

// With the environment variable SLOWMARK_DUMP_VIEWS=FILE.png: a sheet of every 20th test view
// of each landmark, a row per landmark, each view above its local contrast view (sigma 4).
void DumpViews(const std::vector<ViewStream>& eval) {
  const char* path = std::getenv("SLOWMARK_DUMP_VIEWS");
  if (!path) return;
  std::vector<cv::Mat> rows;
  for (const ViewStream& s : eval) {
    std::vector<cv::Mat> cols;
    for (size_t i = 0; i < s.views.size() && cols.size() < 12; i += 20) {
      cv::Mat pair;
      cv::vconcat(s.views[i], LocalContrastView(s.views[i], 4), pair);
      cols.push_back(pair);
    }
    if (cols.empty()) continue;
    while (cols.size() < 12) cols.push_back(cv::Mat::zeros(cols[0].size(), cols[0].type()));
    cv::Mat row;
    cv::hconcat(cols, row);
    rows.push_back(row);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  cv::imwrite(path, sheet);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s MAPPING TEST LABELS [MIN_BOX_HEIGHT_PX] [regression|lighting|capacity|local|local-fine|local-4] [TEST_DETECTIONS]\n", argv[0]);
    return 2;
  }
  DefaultProgressOptions().quiet = true;
  const double min_h = argc > 4 ? std::atof(argv[4]) : 8.0;
  const std::string set = argc > 5 ? argv[5] : "regression";
  const Recording mapping = ReadRecording(argv[1]);
  const Recording test = ReadRecording(argv[2]);
  std::map<int, std::pair<double, double>> view_size;
  for (const LabelRow& l : ReadLabels(argv[3])) {
    auto& v = view_size[l.landmark];
    v.first = std::max(v.first, l.box.w);
    v.second = std::max(v.second, l.box.h);
  }
  const std::vector<ViewStream> train = Streams(mapping, OracleRows(mapping, min_h), view_size);
  // With a 6th argument (a detections.csv of the test recording), the test views are cut at
  // those detections instead of the truth boxes: the training side stays the oracle's.
  const std::vector<ViewStream> eval =
      Streams(test, argc > 6 ? ReadDetections(argv[6]) : OracleRows(test, min_h), view_size);
  std::printf("oracle boxes >= %.0f px high; views per landmark (mapping / test):", min_h);
  for (size_t i = 0; i < train.size(); ++i) std::printf(" %d: %zu / %zu", train[i].landmark, train[i].views.size(),
                                                        eval[i].views.size());
  DumpViews(eval);
  std::vector<long> all_frames;
  for (const auto& f : mapping.frames) all_frames.push_back(f.frame);
  const RowMatrix path = TargetsOf(mapping, all_frames);
  std::printf("\n\n| configuration | landmark | validation median | test median | test mean | test median within 0.5 m of the mapping path (views) | top degree |\n"
              "|---|---|---|---|---|---|---|\n");
  for (const Config& c : Configs(set)) {
    bench::WeightedFusion fused;
    const std::vector<ViewStream> train_c = Transformed(train, c), eval_c = Transformed(eval, c);
    for (size_t i = 0; i < train.size(); ++i) {
      const ViewStream& s = train_c[i];
      const std::vector<bool> mask =
          ValidationMask(s.frames.size(), SplitOptions());
      EstimatorReport report;
      const LandmarkSfaEstimator est = TrainLandmarkSfa(s, TargetsOf(mapping, s.frames), mask, c.options, &report);
      const RowMatrix pred = est.Predict(eval_c[i].views, 2);
      const RowMatrix truth = TargetsOf(test, eval[i].frames);
      const Eigen::VectorXd err = sfa::RowErrors(pred, truth);
      long n_near = 0;
      const double near_median = MedianWhere(err, NearPath(truth, path, 0.5), &n_near);
      std::printf("| %s | %d | %.2f m | %.2f m | %.2f m | %.2f m (%ld) | %d%s |\n", c.name.c_str(), s.landmark,
                  report.validation_median, sfa::Median(err), err.mean(), near_median, n_near, report.top_degree,
                  (", " + report.view_normalization).c_str());
      std::fflush(stdout);
      fused.Add(eval[i].frames, pred, report.validation_median);
    }
    const Eigen::VectorXd err = fused.Errors(test);
    long n_near = 0;
    const double near_median = MedianWhere(err, NearPath(TargetsOf(test, fused.Frames()), path, 0.5), &n_near);
    std::printf("| %s | fused (%zu of %zu frames) | | %.2f m | %.2f m | %.2f m (%ld) | |\n", c.name.c_str(),
                size_t(err.size()), test.frames.size(), sfa::Median(err), err.mean(), near_median, n_near);
  }
  return 0;
}
