#include "localize/fourier_sfa.h"

#include "core/error.h"
#include "localize/landmark_sfa.h"
#include "core/model_folder.h"

namespace slowmark {

sfa::FourierOptions FourierSfaOptions::DefaultFourier() {
  sfa::FourierOptions f;
  f.num_frequencies = 8;
  f.rows = 30;
  f.grey = true;
  return f;
}

std::vector<sfa::SfaNodeOptions> FourierSfaOptions::DefaultNodes() {
  sfa::SfaNodeOptions a;
  a.reduce_dim = 16;
  a.output_dim = 16;
  a.degree = 2;
  a.noise_std = 0.01;
  a.clip = 4;
  sfa::SfaNodeOptions b = a;
  b.reduce_dim = 0;
  b.output_dim = 16;
  b.random_seed = 2;
  return {a, b};
}

std::vector<sfa::RegressionOptions> FourierSfaOptions::DefaultRegressions() { return RegressionCandidates(); }

void FourierSfaOptions::Check() const {
  fourier.Check();
  if (nodes.empty()) throw UsageError("FourierSfaOptions.nodes: needs at least one node");
  for (const auto& n : nodes) n.Check();
  if (regression.empty()) throw UsageError("FourierSfaOptions.regression: needs at least one candidate");
  for (const auto& r : regression) r.Check();
}

FourierSfaEstimator::FourierSfaEstimator(FourierSfaOptions options, std::vector<sfa::SfaNode> nodes,
                                         sfa::RidgeRegressor regressor)
    : options_(std::move(options)), nodes_(std::move(nodes)), regressor_(std::move(regressor)) {}

RowMatrix FourierSfaEstimator::Features(const std::vector<cv::Mat>& panoramas) const {
  return sfa::FourierFeatureMatrix(panoramas, options_.fourier);
}

RowMatrix FourierSfaEstimator::SlowFeatures(const RowMatrix& fourier) const {
  RowMatrix x = fourier;
  for (const sfa::SfaNode& n : nodes_) x = n.Apply(x);
  return x;
}

RowMatrix FourierSfaEstimator::Predict(const std::vector<cv::Mat>& panoramas) const {
  return PredictFromFeatures(Features(panoramas));
}

RowMatrix FourierSfaEstimator::PredictFromFeatures(const RowMatrix& fourier) const {
  RowMatrix xy = regressor_.Predict(SlowFeatures(fourier));
  bounds_.Clamp(&xy);
  return xy;
}

void FourierSfaEstimator::Save(const std::filesystem::path& dir) const {
  ModelWriter w("fourier_sfa_estimator");
  const sfa::FourierOptions& f = options_.fourier;
  w.meta()["fourier"] = {{"num_frequencies", f.num_frequencies}, {"first_frequency", f.first_frequency},
                         {"rows", f.rows}, {"grey", f.grey}};
  for (size_t i = 0; i < nodes_.size(); ++i) w.meta()["nodes"].push_back(nodes_[i].Write(w, "node" + std::to_string(i) + "."));
  w.meta()["regressor"] = regressor_.Write(w, "regressor.");
  w.meta()["area_m"] = {bounds_.min_x, bounds_.min_y, bounds_.max_x, bounds_.max_y};
  w.Save(dir);
}

FourierSfaEstimator FourierSfaEstimator::Load(const std::filesystem::path& dir) {
  const ModelReader r = ModelReader::Load(dir);
  r.RequireType("fourier_sfa_estimator");
  FourierSfaOptions o;
  const auto& fj = r.Meta<nlohmann::json>(r.meta(), "fourier");
  o.fourier.num_frequencies = r.Meta<int>(fj, "num_frequencies");
  o.fourier.first_frequency = r.Meta<int>(fj, "first_frequency");
  o.fourier.rows = r.Meta<int>(fj, "rows");
  o.fourier.grey = r.Meta<bool>(fj, "grey");
  std::vector<sfa::SfaNode> nodes;
  const auto& nj = r.Meta<nlohmann::json>(r.meta(), "nodes");
  for (size_t i = 0; i < nj.size(); ++i) nodes.push_back(sfa::SfaNode::Read(r, nj[i], "node" + std::to_string(i) + "."));
  o.nodes.resize(nodes.size());
  sfa::RidgeRegressor reg = sfa::RidgeRegressor::Read(r, r.Meta<nlohmann::json>(r.meta(), "regressor"), "regressor.");
  FourierSfaEstimator est(o, std::move(nodes), std::move(reg));
  est.set_bounds(ReadArea(r));
  return est;
}

FourierSfaEstimator TrainFourierSfa(const RowMatrix& fourier, const std::vector<long>& frames,
                                    const RowMatrix& targets, const std::vector<bool>& mask,
                                    const FourierSfaOptions& options, EstimatorReport* report) {
  options.Check();
  RowMatrix x = fourier;
  std::vector<sfa::SfaNode> nodes;
  for (const sfa::SfaNodeOptions& no : options.nodes) {
    const std::vector<RowMatrix> sequences = TrainingSequences(x, frames, mask);
    if (sequences.empty()) throw Error("Fourier-SFA: no training sequences of 2 or more consecutive frames");
    nodes.push_back(sfa::FitSfaNode(sequences, no));
    x = nodes.back().Apply(x);
  }
  // Ridge alone: the baseline keeps the paper's regression.
  sfa::RidgeRegressor reg = FitAndValidate(x, targets, mask, options.regression, {}, report).ridge();
  FourierSfaEstimator est(options, std::move(nodes), std::move(reg));
  est.set_bounds(AreaBounds::Of(targets));
  return est;
}

}  // namespace slowmark
