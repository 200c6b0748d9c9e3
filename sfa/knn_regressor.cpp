#include "sfa/knn_regressor.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/options.h"
#include "core/model_folder.h"

namespace slowmark::sfa {

void KnnOptions::Check() const {
  CheckOption(num_features >= 1 && num_features <= kMaxSfaDim, "KnnOptions", "num_features",
              "must be 1..8192", num_features);
  CheckOption(k >= 1 && k <= 100000, "KnnOptions", "k", "must be 1..100000", k);
}

KnnRegressor FitKnn(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                    const KnnOptions& options) {
  options.Check();
  if (features.rows() != targets.rows() || features.rows() == 0)
    throw Error("kNN regression: " + std::to_string(features.rows()) + " feature rows and " +
                std::to_string(targets.rows()) + " target rows (need the same number, > 0)");
  if (features.cols() < options.num_features)
    throw Error("kNN regression: " + std::to_string(options.num_features) + " features asked for, " +
                std::to_string(features.cols()) + " given");
  KnnRegressor model;
  model.k_ = options.k;
  model.features_ = features.leftCols(options.num_features);
  model.targets_ = targets;
  return model;
}

RowMatrix KnnRegressor::Predict(const Eigen::Ref<const RowMatrix>& features) const {
  const long m = features_.cols(), n_train = features_.rows(), outputs = targets_.cols();
  if (features.cols() < m)
    throw Error("kNN regression: the model uses " + std::to_string(m) + " features, " +
                std::to_string(features.cols()) + " given");
  RowMatrix out(features.rows(), outputs);
  if (n_train == 0 || features.rows() == 0) return out.setZero();
  const Eigen::VectorXd train_sq = features_.rowwise().squaredNorm();
  const long kk = std::min<long>(k_, n_train);
  std::vector<std::pair<double, long>> dist(static_cast<size_t>(n_train));
  constexpr long kChunk = 256;  // queries per blocked distance product
  for (long r0 = 0; r0 < features.rows(); r0 += kChunk) {
    const long n = std::min(kChunk, features.rows() - r0);
    const RowMatrix q = features.middleRows(r0, n).leftCols(m);
    // ‖q − t‖² = ‖q‖² + ‖t‖² − 2 q·t, the cross terms as one matrix product.
    const RowMatrix cross = q * features_.transpose();
    for (long i = 0; i < n; ++i) {
      const double q_sq = q.row(i).squaredNorm();
      for (long j = 0; j < n_train; ++j) dist[size_t(j)] = {std::max(0.0, q_sq + train_sq(j) - 2.0 * cross(i, j)), j};
      std::nth_element(dist.begin(), dist.begin() + (kk - 1), dist.end());
      double weight_sum = 0;
      out.row(r0 + i).setZero();
      for (long c = 0; c < kk; ++c) {
        const double w = 1.0 / (std::sqrt(dist[size_t(c)].first) + 1e-3);
        out.row(r0 + i) += w * targets_.row(dist[size_t(c)].second);
        weight_sum += w;
      }
      out.row(r0 + i) /= weight_sum;
    }
  }
  return out;
}

nlohmann::json KnnRegressor::Write(ModelWriter& writer, const std::string& prefix) const {
  writer.Put(prefix + "features", features_);
  writer.Put(prefix + "targets", targets_);
  return {{"num_features", features_.cols()}, {"k", k_}, {"samples", features_.rows()}, {"output_dim", targets_.cols()}};
}

KnnRegressor KnnRegressor::Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix) {
  KnnRegressor model;
  const long m = reader.Meta<long>(meta, "num_features"), n = reader.Meta<long>(meta, "samples");
  const long outputs = reader.Meta<long>(meta, "output_dim");
  model.k_ = reader.Meta<int>(meta, "k");
  if (m < 1 || n < 1 || outputs < 1 || model.k_ < 1)
    throw Error((reader.dir() / "model.json").string() + ": kNN regressor '" + prefix +
                "': num_features, samples, output_dim and k must be >= 1");
  model.features_ = reader.Get(prefix + "features", n, m);
  model.targets_ = reader.Get(prefix + "targets", n, outputs);
  return model;
}

}  // namespace slowmark::sfa
