// Landmark-SFA ablation with oracle boxes (issue 5): the views are cut at the simulator's truth
// boxes instead of detections, so the SFA networks and regressors are measured apart from the
// detector (an upper bound for the pipeline). For each configuration, every landmark is
// trained on the mapping recording's views and evaluated on the test recording's views; the
// fused error uses weights 1 / validation median, as the pipeline does.
//
//   landmark_sfa_tuning MAPPING TEST LABELS [MIN_BOX_HEIGHT_PX=8] [CONFIGS=regression|lighting|capacity]
// CONFIGS "regression": the regression / noise configurations of docs/results/sfa_tuning.md
// (one fixed network each); "capacity": fixed networks with a quadratic or linear top layer,
// with and without per-view brightness / contrast normalization, against the default choice
// among them on the held-out blocks; "lighting": the same plus normalization alone and two
// linear top layers (for tests under another light than the mapping run's).
// LABELS (labels.csv) gives each landmark's view box: the largest labelled box, as the
// detector's models have it.
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <tuple>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/recording.h"
#include "core/truth.h"
#include "landmarks/labels.h"
#include "localize/landmark_sfa.h"
#include "localize/sequences.h"
#include "sfa/regression.h"
#include "bench/weighted_fusion.h"

namespace {

using namespace slowmark;
using bench::TargetsOf;

struct Config {
  std::string name;
  LandmarkSfaOptions options;
};

// One fixed network: the default layers with their own top degree, views as they are (the
// defaults choose among four networks on the held-out blocks: localize/landmark_sfa.h).
LandmarkSfaOptions Fixed(bool normalize = false, int linear_top_layers = 0) {
  LandmarkSfaOptions o;
  o.top_degrees.clear();
  o.view_normalizations = {normalize};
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
            {"fixed: linear top", Fixed(false, 1)},
            {"fixed: normalized views, linear top", Fixed(true, 1)},
            {"chosen on the held-out blocks (default)", chosen}};
  if (set == "lighting")
    return {{"fixed: quadratic top (the paper's)", Fixed()},
            {"fixed: normalized views", Fixed(true)},
            {"fixed: linear top", Fixed(false, 1)},
            {"fixed: normalized views, linear top", Fixed(true, 1)},
            {"fixed: normalized views, top 2 layers linear", Fixed(true, 2)},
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s MAPPING TEST LABELS [MIN_BOX_HEIGHT_PX] [regression|lighting|capacity]\n", argv[0]);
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
  const std::vector<ViewStream> eval = Streams(test, OracleRows(test, min_h), view_size);
  std::printf("oracle boxes >= %.0f px high; views per landmark (mapping / test):", min_h);
  for (size_t i = 0; i < train.size(); ++i) std::printf(" %d: %zu / %zu", train[i].landmark, train[i].views.size(),
                                                        eval[i].views.size());
  std::printf("\n\n| configuration | landmark | validation median | test median | test mean | top degree |\n"
              "|---|---|---|---|---|---|\n");
  for (const Config& c : Configs(set)) {
    bench::WeightedFusion fused;
    for (size_t i = 0; i < train.size(); ++i) {
      const ViewStream& s = train[i];
      const std::vector<bool> mask =
          ValidationMask(s.frames.size(), SplitOptions());
      EstimatorReport report;
      const LandmarkSfaEstimator est = TrainLandmarkSfa(s, TargetsOf(mapping, s.frames), mask, c.options, &report);
      const RowMatrix pred = est.Predict(eval[i].views, 2);
      const RowMatrix truth = TargetsOf(test, eval[i].frames);
      const Eigen::VectorXd err = sfa::RowErrors(pred, truth);
      std::printf("| %s | %d | %.2f m | %.2f m | %.2f m | %d%s |\n", c.name.c_str(), s.landmark,
                  report.validation_median, sfa::Median(err), err.mean(), report.top_degree,
                  report.normalized_views ? ", normalized" : "");
      std::fflush(stdout);
      fused.Add(eval[i].frames, pred, report.validation_median);
    }
    const Eigen::VectorXd err = fused.Errors(test);
    std::printf("| %s | fused (%zu of %zu frames) | | %.2f m | %.2f m | |\n", c.name.c_str(), size_t(err.size()),
                test.frames.size(), sfa::Median(err), err.mean());
  }
  return 0;
}
