#include "sfa/regression.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/options.h"
#include "sfa/expansion.h"
#include "sfa/simd_kernels.h"

namespace slowmark::sfa {

void RegressionOptions::Check() const {
  CheckOption(num_features >= 1 && num_features <= kMaxSfaDim, "RegressionOptions", "num_features",
              "must be 1..8192", num_features);
  CheckOption(degree >= 1 && degree <= 3, "RegressionOptions", "degree", "must be 1, 2 or 3", degree);
  CheckOption(!lambdas.empty(), "RegressionOptions", "lambdas", "must not be empty", lambdas.size());
  for (double l : lambdas) CheckOption(l > 0 && std::isfinite(l), "RegressionOptions", "lambdas", "must be > 0", l);
  CheckOption(folds >= 2 && folds <= 1000, "RegressionOptions", "folds", "must be 2..1000", folds);
}

Eigen::VectorXd RowErrors(const Eigen::Ref<const RowMatrix>& predicted, const Eigen::Ref<const RowMatrix>& targets) {
  SLOWMARK_CHECK(predicted.rows() == targets.rows() && predicted.cols() == targets.cols()) << "shape mismatch";
  return (predicted - targets).rowwise().norm();
}

double Median(Eigen::VectorXd values) {
  SLOWMARK_CHECK(values.size() > 0) << "median of nothing";
  const Eigen::Index mid = values.size() / 2;
  std::nth_element(values.data(), values.data() + mid, values.data() + values.size());
  double median = values(mid);
  if (values.size() % 2 == 0) median = 0.5 * (median + *std::max_element(values.data(), values.data() + mid));
  return median;
}

namespace {
void CheckShapes(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                 int num_features) {
  if (features.rows() != targets.rows())
    throw Error("regression: " + std::to_string(features.rows()) + " feature rows but " +
                std::to_string(targets.rows()) + " target rows");
  if (features.cols() < num_features)
    throw Error("regression: " + std::to_string(num_features) + " features requested, only " +
                std::to_string(features.cols()) + " available");
  if (targets.cols() < 1) throw Error("regression: no target columns");
  if (!features.allFinite() || !targets.allFinite()) throw Error("regression: features or targets are not finite");
}
}  // namespace

// The standardized expansion of one training set and its normal equations, which do not depend
// on λ: every λ of the grid (and every fold's) then costs one d × d solve, not a new expansion
// and Gram matrix.
struct RidgeSystem {
  RidgeSystem(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
              int num_features, int degree);
  RidgeRegressor Solve(double lambda) const;

  int num_features, degree;
  long n;
  Eigen::RowVectorXd offset, scale, target_mean;
  Eigen::MatrixXd gram;  // zᵀz of the standardized expansion z, lower triangle (d × d)
  Eigen::MatrixXd rhs;   // zᵀ(targets − target_mean), d × outputs
};

RidgeSystem::RidgeSystem(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                         int num_features_in, int degree_in)
    : num_features(num_features_in), degree(degree_in), n(long(features.rows())) {
  CheckShapes(features, targets, num_features);
  if (n < 2) throw Error("regression: need at least 2 samples, got " + std::to_string(n));
  RowMatrix z = PolynomialExpand(features.leftCols(num_features), degree);
  offset = z.colwise().mean();
  z.rowwise() -= offset;
  const Eigen::RowVectorXd sd = (z.colwise().squaredNorm() / double(n)).cwiseSqrt();
  scale = sd.unaryExpr([](double s) { return s > 1e-12 ? 1.0 / s : 0.0; });
  z = z.array().rowwise() * scale.array();
  target_mean = targets.colwise().mean();
  const RowMatrix centred = targets.rowwise() - target_mean;
  gram = Eigen::MatrixXd::Zero(z.cols(), z.cols());
  if (simd::Available())
    simd::AddGramLower(z.data(), z.rows(), z.cols(), z.outerStride(), gram.data(), gram.outerStride());
  else
    gram.selfadjointView<Eigen::Lower>().rankUpdate(z.transpose());
  rhs = z.transpose() * centred;
}

// W = (zᵀz + λ·N·I)⁻¹ zᵀ(targets − mean): the matrix is positive definite for λ > 0, so a
// (blocked) Cholesky factorization solves it; where rounding defeats it (λ tiny against a
// rank-deficient zᵀz), the pivoting LDLᵀ factorization does.
RidgeRegressor RidgeSystem::Solve(double lambda) const {
  RidgeRegressor model;
  model.num_features_ = num_features;
  model.degree_ = degree;
  model.lambda_ = lambda;
  model.offset_ = offset;
  model.scale_ = scale;
  model.bias_ = target_mean;
  Eigen::MatrixXd a = gram;
  a.diagonal().array() += lambda * double(n);
  model.weights_ = rhs;
  bool solved = false;
  if (simd::Available()) {
    solved = simd::CholeskySolveInPlace(a.data(), a.rows(), a.outerStride(), model.weights_.data(),
                                        model.weights_.cols(), model.weights_.outerStride());
  } else {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(a);
    if ((solved = llt.info() == Eigen::Success)) llt.solveInPlace(model.weights_);
  }
  if (!solved) {
    a = gram;
    a.diagonal().array() += lambda * double(n);
    model.weights_ = a.selfadjointView<Eigen::Lower>().ldlt().solve(rhs);
  }
  return model;
}

RidgeRegressor FitRidge(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                        int num_features, int degree, double lambda) {
  return RidgeSystem(features, targets, num_features, degree).Solve(lambda);
}

RowMatrix RidgeRegressor::Predict(const Eigen::Ref<const RowMatrix>& features) const {
  if (features.cols() < num_features_)
    throw Error("regression: model uses " + std::to_string(num_features_) + " features, input has " +
                std::to_string(features.cols()));
  RowMatrix z = PolynomialExpand(features.leftCols(num_features_), degree_);
  z.rowwise() -= offset_;
  z = z.array().rowwise() * scale_.array();
  RowMatrix out = z * weights_;
  out.rowwise() += bias_;
  return out;
}

namespace {
// Held-out predictions for every sample, one matrix per λ of the grid, from contiguous folds.
std::vector<RowMatrix> CrossValidatedPredictions(const Eigen::Ref<const RowMatrix>& features,
                                                 const Eigen::Ref<const RowMatrix>& targets,
                                                 const RegressionOptions& options) {
  const long n = long(features.rows());
  std::vector<RowMatrix> predicted(options.lambdas.size(), RowMatrix(n, targets.cols()));
  for (int fold = 0; fold < options.folds; ++fold) {
    const long begin = n * fold / options.folds, end = n * (fold + 1) / options.folds;
    RowMatrix train_x(n - (end - begin), features.cols()), train_y(n - (end - begin), targets.cols());
    train_x << features.topRows(begin), features.bottomRows(n - end);
    train_y << targets.topRows(begin), targets.bottomRows(n - end);
    const RidgeSystem system(train_x, train_y, options.num_features, options.degree);
    for (size_t k = 0; k < options.lambdas.size(); ++k)
      predicted[k].middleRows(begin, end - begin) =
          system.Solve(options.lambdas[k]).Predict(features.middleRows(begin, end - begin));
  }
  return predicted;
}
}  // namespace

RidgeRegressor TrainRegressor(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                              const RegressionOptions& options, RegressionReport* report) {
  options.Check();
  CheckShapes(features, targets, options.num_features);
  const long n = long(features.rows());
  if (n < 2L * options.folds)
    throw Error("regression: " + std::to_string(n) + " samples are too few for " + std::to_string(options.folds) +
                "-fold cross-validation (need >= " + std::to_string(2 * options.folds) + ")");
  RegressionReport result;
  result.samples = n;
  double best = INFINITY;
  Eigen::VectorXd best_errors;
  const std::vector<RowMatrix> predicted = CrossValidatedPredictions(features, targets, options);
  for (size_t k = 0; k < options.lambdas.size(); ++k) {
    const double lambda = options.lambdas[k];
    const Eigen::VectorXd errors = RowErrors(predicted[k], targets);
    const double mean = errors.allFinite() ? errors.mean() : INFINITY;
    result.cv_mean_errors.push_back(mean);
    if (mean < best) {
      best = mean;
      best_errors = errors;
      result.lambda = lambda;
    }
  }
  if (!std::isfinite(best)) throw Error("regression: every candidate lambda gave non-finite errors");
  result.validation_mean_error = best;
  result.validation_median_error = Median(best_errors);
  RidgeRegressor model = FitRidge(features, targets, options.num_features, options.degree, result.lambda);
  const Eigen::VectorXd train_errors = RowErrors(model.Predict(features), targets);
  result.train_mean_error = train_errors.mean();
  result.train_median_error = Median(train_errors);
  if (report) *report = result;
  return model;
}

nlohmann::json RidgeRegressor::Write(ModelWriter& writer, const std::string& prefix) const {
  writer.Put(prefix + "offset", offset_);
  writer.Put(prefix + "scale", scale_);
  writer.Put(prefix + "weights", weights_);
  writer.Put(prefix + "bias", bias_);
  return {{"num_features", num_features_}, {"degree", degree_}, {"lambda", lambda_},
          {"expanded_dim", weights_.rows()}, {"output_dim", weights_.cols()}};
}

RidgeRegressor RidgeRegressor::Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix) {
  RidgeRegressor model;
  model.num_features_ = reader.Meta<int>(meta, "num_features");
  model.degree_ = reader.Meta<int>(meta, "degree");
  model.lambda_ = reader.Meta<double>(meta, "lambda");
  const std::string where = (reader.dir() / "model.json").string() + ": regressor '" + prefix + "'";
  if (model.num_features_ < 1 || model.degree_ < 1 || model.degree_ > 3) throw Error(where + ": bad num_features or degree");
  const long expanded = ExpandedDim(model.num_features_, model.degree_);
  const long outputs = reader.Meta<long>(meta, "output_dim");
  if (reader.Meta<long>(meta, "expanded_dim") != expanded || outputs < 1) throw Error(where + ": inconsistent shapes");
  model.offset_ = reader.Get(prefix + "offset", 1, expanded);
  model.scale_ = reader.Get(prefix + "scale", 1, expanded);
  model.weights_ = reader.Get(prefix + "weights", expanded, outputs);
  model.bias_ = reader.Get(prefix + "bias", 1, outputs);
  return model;
}

void RidgeRegressor::Save(const std::filesystem::path& dir) const {
  ModelWriter writer("ridge_regressor");
  writer.meta()["regressor"] = Write(writer, "regressor.");
  writer.Save(dir);
}

RidgeRegressor RidgeRegressor::Load(const std::filesystem::path& dir) {
  const ModelReader reader = ModelReader::Load(dir);
  reader.RequireType("ridge_regressor");
  return Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "regressor"), "regressor.");
}

}  // namespace slowmark::sfa
