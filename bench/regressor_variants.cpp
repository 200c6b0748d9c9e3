// Regressors from a mapped model's slow features to (x, y) (issue 5 analysis): the ridge
// regressor (the candidates of localize/landmark_sfa.h, chosen on the held-out blocks) against
// k-nearest-neighbour regression in the space of the slowest M features (sfa/knn_regressor.h),
// alone and in a mean with the ridge prediction, and the choice `slowmark map` makes. The SFA networks are
// the model's own (trained by `slowmark map`, which never showed them the held-out blocks);
// only the regressor on top changes. For every variant: each landmark's held-out median (on
// the mapping recording's held-out blocks, the regressor fitted on the other rows) and test
// median (the regressor refitted on all rows, as `map` does), and the fused test median with
// weights 1 / held-out median.
//
//   regressor_variants MAPPING TEST MODEL [MAP_DETECTIONS.csv TEST_DETECTIONS.csv]
// Without the detection files the model's detector runs on both recordings (and the rows are
// written to MODEL/../regressor_variants_{map,test}_detections.csv for the next run).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/recording.h"
#include "landmarks/detections.h"
#include "landmarks/detector.h"
#include "landmarks/views.h"
#include "localize/landmark_sfa.h"
#include "localize/localization_model.h"
#include "localize/sequences.h"
#include "sfa/regression.h"
#include "bench/weighted_fusion.h"

namespace {

using namespace slowmark;
using bench::TargetsOf;
namespace fs = std::filesystem;

std::vector<DetectionRow> Detections(const Recording& rec, const LandmarkDetector& detector, const fs::path& cache,
                                     const char* given) {
  if (given) return ReadDetections(given);
  if (fs::exists(cache)) return ReadDetections(cache);
  DetectRecordingOptions o;
  std::vector<DetectionRow> rows = DetectRecording(rec, detector, o);
  WriteDetections(cache, rows);
  return rows;
}

struct Variant {
  std::string name;
  enum Kind { kRidge, kKnn, kMean, kChosen } kind = kRidge;
  sfa::KnnOptions knn;
};

struct Landmark {
  int id = 0;
  RowMatrix map_f, map_y, test_f, test_y;
  std::vector<long> test_frames;
  std::vector<bool> mask;
  LandmarkSfaEstimator est;
};

// (held-out predictions, test predictions) of one variant, clamped to the mapped area as the
// estimator clamps.
std::pair<RowMatrix, RowMatrix> Predictions(const Landmark& l, const Variant& v) {
  const RowMatrix train_f = SelectRows(l.map_f, l.mask, false), train_y = SelectRows(l.map_y, l.mask, false);
  const RowMatrix val_f = SelectRows(l.map_f, l.mask, true);
  RowMatrix val, pred;
  if (v.kind == Variant::kKnn) {
    val = sfa::FitKnn(train_f, train_y, v.knn).Predict(val_f);
    pred = sfa::FitKnn(l.map_f, l.map_y, v.knn).Predict(l.test_f);
  } else {
    // kRidge: ridge alone; kMean: the mean with v.knn; kChosen: as `slowmark map` chooses.
    const std::vector<sfa::KnnOptions> knn = v.kind == Variant::kRidge  ? std::vector<sfa::KnnOptions>{}
                                             : v.kind == Variant::kMean ? std::vector<sfa::KnnOptions>{v.knn}
                                                                        : LandmarkSfaOptions::DefaultKnn();
    EstimatorReport r;
    const PositionRegressor reg = FitAndValidate(l.map_f, l.map_y, l.mask, RegressionCandidates(), knn, &r);
    PositionRegressor held_out(sfa::FitRidge(train_f, train_y, r.num_features, r.degree, r.lambda));
    if (!reg.knn().empty()) {
      sfa::KnnOptions o;
      o.num_features = r.knn_features;
      o.k = r.knn_k;
      held_out = PositionRegressor(held_out.ridge(), sfa::FitKnn(train_f, train_y, o));
    }
    val = held_out.Predict(val_f);
    pred = reg.Predict(l.test_f);
  }
  l.est.bounds().Clamp(&val);
  l.est.bounds().Clamp(&pred);
  return {val, pred};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 6) {
    std::fprintf(stderr, "usage: %s MAPPING TEST MODEL [MAP_DETECTIONS.csv TEST_DETECTIONS.csv]\n", argv[0]);
    return 2;
  }
  const Recording mapping = ReadRecording(argv[1]);
  const Recording test = ReadRecording(argv[2]);
  const fs::path model = argv[3];
  const ModelManifest manifest = ReadManifest(model);
  const LandmarkDetector detector = LandmarkDetector::Load(model / manifest.detector_folder);
  const fs::path cache = fs::absolute(model).parent_path() / "regressor_variants_";
  const auto map_rows = Detections(mapping, detector, cache.string() + "map_detections.csv", argc == 6 ? argv[4] : nullptr);
  const auto test_rows = Detections(test, detector, cache.string() + "test_detections.csv", argc == 6 ? argv[5] : nullptr);
  ViewOptions vo;
  const std::vector<ViewStream> map_streams = ExtractViewStreams(mapping, map_rows, detector, vo);
  const std::vector<ViewStream> test_streams = ExtractViewStreams(test, test_rows, detector, vo);
  DefaultProgressOptions().quiet = true;
  std::vector<Landmark> landmarks;
  for (const EstimatorEntry& e : manifest.estimators) {
    Landmark l;
    l.id = e.landmark_id;
    l.est = LandmarkSfaEstimator::Load(model / e.folder);
    for (const ViewStream& s : map_streams)
      if (s.landmark == l.id) {
        l.map_f = l.est.Features(s.views);
        l.map_y = TargetsOf(mapping, s.frames);
        l.mask = ValidationMask(s.frames.size(), SplitOptions());
      }
    for (const ViewStream& s : test_streams)
      if (s.landmark == l.id) {
        l.test_f = l.est.Features(s.views);
        l.test_y = TargetsOf(test, s.frames);
        l.test_frames = s.frames;
      }
    std::fprintf(stderr, "landmark %d: %ld mapping views, %ld test views\n", l.id, long(l.map_f.rows()), long(l.test_f.rows()));
    landmarks.push_back(std::move(l));
  }
  std::vector<Variant> variants = {{"ridge alone (the model's)", Variant::kRidge, {}},
                                   {"chosen on the held-out blocks: ridge, or its mean with kNN (map's default)",
                                    Variant::kChosen, {}}};
  for (int m : {8, 12, 16})
    for (int k : {3, 5, 10, 20}) {
      sfa::KnnOptions o;
      o.num_features = m;
      o.k = k;
      const std::string name = "knn m=" + std::to_string(m) + " k=" + std::to_string(k);
      variants.push_back({name, Variant::kKnn, o});
      variants.push_back({"mean of ridge and " + name, Variant::kMean, o});
    }
  std::printf("| regressor | held-out medians (per landmark) | test medians | fused test median | fused mean |\n"
              "|---|---|---|---|---|\n");
  for (const Variant& v : variants) {
    bench::WeightedFusion fused;
    std::string held, tested;
    for (const Landmark& l : landmarks) {
      if (l.map_f.rows() == 0 || l.test_f.rows() == 0) continue;
      const auto [val, pred] = Predictions(l, v);
      const double val_median = sfa::Median(sfa::RowErrors(val, SelectRows(l.map_y, l.mask, true)));
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%.2f", held.empty() ? "" : " / ", val_median);
      held += buf;
      std::snprintf(buf, sizeof buf, "%s%.2f", tested.empty() ? "" : " / ", sfa::Median(sfa::RowErrors(pred, l.test_y)));
      tested += buf;
      fused.Add(l.test_frames, pred, val_median);
    }
    const Eigen::VectorXd err = fused.Errors(test);
    std::printf("| %s | %s m | %s m | %.3f m | %.2f m |\n", v.name.c_str(), held.c_str(), tested.c_str(),
                sfa::Median(err), err.mean());
    std::fflush(stdout);
  }
  return 0;
}
