// Fourier-SFA ablation (issue 5): trains the whole-panorama baseline with several
// configurations on one mapping recording and reports each one's validation and test median
// error, so that defaults are chosen from measurements. The Fourier features of both
// recordings are computed once per feature configuration.
//
//   fourier_sfa_tuning MAPPING TEST
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/recording.h"
#include "localize/evaluation.h"
#include "localize/pipeline.h"
#include "sfa/regression.h"

namespace {

using namespace slowmark;

struct Config {
  std::string name;
  FourierSfaOptions options;
};

FourierSfaOptions WithNodes(int reduce, int mid, int out, double noise, int regression_features, int degree) {
  FourierSfaOptions o;
  o.nodes[0].reduce_dim = reduce;
  o.nodes[0].output_dim = mid;
  o.nodes[0].noise_std = noise;
  o.nodes[1].output_dim = out;
  o.nodes[1].noise_std = noise;
  o.regression.resize(1);
  o.regression[0].num_features = regression_features;
  o.regression[0].degree = degree;
  return o;
}

std::vector<Config> Configs() {
  std::vector<Config> c;
  c.push_back({"default", FourierSfaOptions()});
  c.push_back({"16 > 16 > 16, regress 16 deg 3, noise 0.01", WithNodes(16, 16, 16, 0.01, 16, 3)});
  c.push_back({"16 > 16 > 16, regress 16 deg 3, noise 0", WithNodes(16, 16, 16, 0.0, 16, 3)});
  c.push_back({"16 > 16 > 16, regress 16 deg 3, noise 0.02", WithNodes(16, 16, 16, 0.02, 16, 3)});
  c.push_back({"16 > 16 > 20, regress 20 deg 3, noise 0.01", WithNodes(16, 16, 20, 0.01, 20, 3)});
  c.push_back({"24 > 24 > 16, regress 16 deg 3, noise 0.01", WithNodes(24, 24, 16, 0.01, 16, 3)});
  return c;
}

std::string FeatureKey(const sfa::FourierOptions& f) {
  return std::to_string(f.num_frequencies) + "/" + std::to_string(f.first_frequency) + "/" + std::to_string(f.rows) +
         "/" + std::to_string(f.grey);
}

std::vector<long> FrameIds(const Recording& r) {
  std::vector<long> ids;
  for (const auto& f : r.frames) ids.push_back(f.frame);
  return ids;
}

RowMatrix Truth(const Recording& r) {
  RowMatrix t(long(r.frames.size()), 2);
  for (size_t i = 0; i < r.frames.size(); ++i) t.row(long(i)) << r.frames[i].truth->x, r.frames[i].truth->y;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MAPPING TEST\n", argv[0]);
    return 2;
  }
  DefaultProgressOptions().quiet = true;
  const Recording mapping = ReadRecording(argv[1]);
  const Recording test = ReadRecording(argv[2]);
  const std::vector<long> frames = FrameIds(mapping);
  const RowMatrix targets = Truth(mapping), test_truth = Truth(test);
  const std::vector<bool> mask = ValidationMask(frames.size(), SplitOptions());
  std::map<std::string, std::pair<RowMatrix, RowMatrix>> features;
  std::printf("| configuration | train median | validation median | test median | test mean |\n|---|---|---|---|---|\n");
  for (const Config& c : Configs()) {
    const std::string key = FeatureKey(c.options.fourier);
    if (!features.count(key))
      features[key] = {RecordingFourierFeatures(mapping, c.options.fourier, 128),
                       RecordingFourierFeatures(test, c.options.fourier, 128)};
    EstimatorReport report;
    const FourierSfaEstimator est =
        TrainFourierSfa(features[key].first, frames, targets, mask, c.options, &report);
    const Eigen::VectorXd err = sfa::RowErrors(est.PredictFromFeatures(features[key].second), test_truth);
    std::printf("| %s | %.2f m | %.2f m | %.2f m | %.2f m |\n", c.name.c_str(), report.train_median,
                report.validation_median, sfa::Median(err), err.mean());
    std::fflush(stdout);
  }
  return 0;
}
