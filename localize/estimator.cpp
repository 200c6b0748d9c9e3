#include "localize/estimator.h"

#include "core/error.h"

namespace slowmark {

AreaBounds AreaBounds::Of(const RowMatrix& t, double margin) {
  AreaBounds b;
  if (t.rows() == 0) return b;
  b.min_x = t.col(0).minCoeff() - margin;
  b.max_x = t.col(0).maxCoeff() + margin;
  b.min_y = t.col(1).minCoeff() - margin;
  b.max_y = t.col(1).maxCoeff() + margin;
  return b;
}

void AreaBounds::Clamp(RowMatrix* xy) const {
  xy->col(0) = xy->col(0).cwiseMax(min_x).cwiseMin(max_x);
  xy->col(1) = xy->col(1).cwiseMax(min_y).cwiseMin(max_y);
}

double ConstantGuessMedian(const RowMatrix& targets, const std::vector<bool>& mask) {
  const RowMatrix train = SelectRows(targets, mask, false), held = SelectRows(targets, mask, true);
  if (train.rows() == 0 || held.rows() == 0) return 0;
  const Eigen::RowVectorXd mean = train.colwise().mean();
  return sfa::Median((held.rowwise() - mean).rowwise().norm());
}

RowMatrix SelectRows(const RowMatrix& samples, const std::vector<bool>& mask, bool keep) {
  long n = 0;
  for (bool m : mask) n += m == keep;
  RowMatrix out(n, samples.cols());
  long r = 0;
  for (long i = 0; i < samples.rows(); ++i)
    if (mask[size_t(i)] == keep) out.row(r++) = samples.row(i);
  return out;
}

std::vector<RowMatrix> TrainingSequences(const RowMatrix& samples, const std::vector<long>& frames,
                                         const std::vector<bool>& mask) {
  std::vector<RowMatrix> out;
  long start = -1;
  auto flush = [&](long end) {
    if (start >= 0 && end - start >= 2) out.push_back(samples.middleRows(start, end - start));
    start = -1;
  };
  for (long i = 0; i < samples.rows(); ++i) {
    if (mask[size_t(i)]) {
      flush(i);
      continue;
    }
    if (start >= 0 && frames[size_t(i)] != frames[size_t(i - 1)] + 1) flush(i);
    if (start < 0) start = i;
  }
  flush(samples.rows());
  return out;
}

RowMatrix PositionRegressor::Predict(const Eigen::Ref<const RowMatrix>& features) const {
  if (knn_.empty()) return ridge_.Predict(features);
  return 0.5 * (ridge_.Predict(features) + knn_.Predict(features));
}

void PositionRegressor::Write(ModelWriter& writer, nlohmann::json* meta) const {
  (*meta)["regressor"] = ridge_.Write(writer, "regressor.");
  if (!knn_.empty()) (*meta)["regressor_knn"] = knn_.Write(writer, "regressor_knn.");
}

PositionRegressor PositionRegressor::Read(const ModelReader& reader, const nlohmann::json& meta) {
  sfa::RidgeRegressor ridge = sfa::RidgeRegressor::Read(reader, reader.Meta<nlohmann::json>(meta, "regressor"), "regressor.");
  if (!meta.contains("regressor_knn")) return PositionRegressor(std::move(ridge));
  return PositionRegressor(std::move(ridge),
                           sfa::KnnRegressor::Read(reader, reader.Meta<nlohmann::json>(meta, "regressor_knn"), "regressor_knn."));
}

namespace {

// Euclidean error of each prediction clamped to `area`.
Eigen::VectorXd ClampedErrors(RowMatrix predicted, const RowMatrix& truth, const AreaBounds& area) {
  area.Clamp(&predicted);
  return sfa::RowErrors(predicted, truth);
}

// Median and mean of ClampedErrors.
std::pair<double, double> HeldOutErrors(const RowMatrix& predicted, const RowMatrix& truth, const AreaBounds& area) {
  const Eigen::VectorXd err = ClampedErrors(predicted, truth, area);
  return {sfa::Median(err), err.mean()};
}

}  // namespace

PositionRegressor FitAndValidate(const RowMatrix& features, const RowMatrix& targets, const std::vector<bool>& mask,
                                 const std::vector<sfa::RegressionOptions>& candidates,
                                 const std::vector<sfa::KnnOptions>& knn_candidates, EstimatorReport* report,
                                 Eigen::VectorXd* held_out_errors) {
  if (candidates.empty()) throw Error("FitAndValidate: no regression candidate");
  const RowMatrix train_x = SelectRows(features, mask, false), train_y = SelectRows(targets, mask, false);
  const RowMatrix val_x = SelectRows(features, mask, true), val_y = SelectRows(targets, mask, true);
  if (val_x.rows() < 5)
    throw Error("only " + std::to_string(val_x.rows()) + " held-out samples: too few to estimate a validation error "
                "(record longer, or the landmark is rarely detected)");
  const AreaBounds area = AreaBounds::Of(targets);
  bool first = true;
  RowMatrix ridge_val;  // the kept ridge candidate's held-out predictions
  for (const sfa::RegressionOptions& candidate : candidates) {
    sfa::RegressionReport rr;
    const sfa::RidgeRegressor reg = sfa::TrainRegressor(train_x, train_y, candidate, &rr);
    RowMatrix val_pred = reg.Predict(val_x);
    const auto [median, mean] = HeldOutErrors(val_pred, val_y, area);
    if (!first && median >= report->validation_median) continue;
    first = false;
    ridge_val = std::move(val_pred);
    report->train_samples = train_x.rows();
    report->validation_samples = val_x.rows();
    report->train_median = rr.train_median_error;
    report->validation_median = median;
    report->validation_mean = mean;
    report->lambda = rr.lambda;
    report->num_features = candidate.num_features;
    report->degree = candidate.degree;
  }
  report->knn_k = report->knn_features = 0;
  const sfa::KnnOptions* kept_knn = nullptr;
  RowMatrix kept_val = ridge_val;
  for (const sfa::KnnOptions& knn : knn_candidates) {
    if (knn.num_features > features.cols()) continue;
    RowMatrix mean_pred = 0.5 * (ridge_val + sfa::FitKnn(train_x, train_y, knn).Predict(val_x));
    const auto [median, mean] = HeldOutErrors(mean_pred, val_y, area);
    if (median >= report->validation_median) continue;
    kept_knn = &knn;
    kept_val = std::move(mean_pred);
    report->validation_median = median;
    report->validation_mean = mean;
    report->knn_k = knn.k;
    report->knn_features = knn.num_features;
  }
  if (held_out_errors) *held_out_errors = ClampedErrors(kept_val, val_y, area);
  sfa::RidgeRegressor ridge = sfa::FitRidge(features, targets, report->num_features, report->degree, report->lambda);
  if (!kept_knn) return PositionRegressor(std::move(ridge));
  return PositionRegressor(std::move(ridge), sfa::FitKnn(features, targets, *kept_knn));
}

}  // namespace slowmark
