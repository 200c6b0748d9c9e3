// k-nearest-neighbour regression from slow features to metric position: a light-weight,
// local alternative to the global ridge regressor (regression.h), for ICIAP §3.3's "light-weight
// position regression on top" of the slow features.
//
// Model: the training samples' slowest M features and their targets, kept as they are. A
// query's prediction is the mean of the targets of its k nearest training samples (Euclidean
// distance over the M features, which SFA outputs at unit variance each), weighted by
// 1 / (distance + 1e-3). Where the mapping run passed often, this follows the local shape of
// the feature-to-position map that a cubic expansion smooths out; where it did not, a
// neighbour may be far (localize/estimator.h averages it with the ridge prediction).
// Prediction cost per query: O(N·M) for N training samples (distances by a blocked matrix
// product, 256 queries at a time).
#pragma once

#include <filesystem>
#include <vector>

#include "sfa/linear_sfa.h"

namespace slowmark::sfa {

struct KnnOptions {
  int num_features = 16;  // M: slowest features used (>= 1; <= the features' columns); max 8192
  int k = 5;              // neighbours (>= 1); max 100000
  void Check() const;
};

class KnnRegressor {
 public:
  KnnRegressor() = default;
  int num_features() const { return int(features_.cols()); }
  int k() const { return k_; }
  long samples() const { return long(features_.rows()); }
  bool empty() const { return features_.rows() == 0; }

  // Predicts rows × output_dim from features (only the first num_features columns are used).
  RowMatrix Predict(const Eigen::Ref<const RowMatrix>& features) const;

  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static KnnRegressor Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);

 private:
  friend KnnRegressor FitKnn(const Eigen::Ref<const RowMatrix>&, const Eigen::Ref<const RowMatrix>&, const KnnOptions&);
  int k_ = 1;
  RowMatrix features_;  // samples × M
  RowMatrix targets_;   // samples × output_dim
};

// Keeps the first options.num_features columns of `features` and the targets. Throws Error on
// mismatched shapes, no samples, or too few feature columns.
KnnRegressor FitKnn(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                    const KnnOptions& options);

}  // namespace slowmark::sfa
