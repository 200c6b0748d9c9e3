// Regression from slow features to metric position (ICIAP §3.3: "we obtain metric space
// representation by computing a regression function from the learned spatial representations
// and odometry data, i.e. the robot's ground truth position (x, y)").
//
// Model: (x, y) = b + Wᵀ·z(f), where f are the slowest M features, z is their polynomial
// expansion (degree 1..3, see expansion.h) standardized to zero mean and unit variance on the
// training data, and W minimizes Σ‖target − prediction‖² + λ·N·‖W‖² (ridge; the intercept b
// is not penalized). λ is chosen from a grid by K-fold cross-validation over contiguous
// blocks of samples (samples are a time series, so random folds would leak neighbours);
// the model is then refit on all samples. Errors are Euclidean distances, in the targets'
// units (metres).
#pragma once

#include <filesystem>
#include <vector>

#include "sfa/linear_sfa.h"

namespace slowmark::sfa {

struct RegressionOptions {
  int num_features = 8;  // M: slowest features used (>= 1; <= the features' columns); max 8192
  int degree = 2;        // expansion degree of the features (1..3)
  std::vector<double> lambdas = {1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0};  // ridge grid (> 0, dimensionless)
  int folds = 5;         // cross-validation folds (>= 2), contiguous blocks (max 1000)
  void Check() const;
};

struct RegressionReport {
  double lambda = 0;                // chosen ridge strength
  double train_mean_error = 0;      // mean Euclidean error on the training samples, metres
  double train_median_error = 0;    // median, metres
  double validation_mean_error = 0;    // cross-validated mean error at the chosen λ, metres
  double validation_median_error = 0;  // cross-validated median error at the chosen λ, metres
  std::vector<double> cv_mean_errors;  // cross-validated mean error per candidate λ, metres
  long samples = 0;
};

struct RidgeSystem;  // regression.cpp: one training set's normal equations, shared by every λ

class RidgeRegressor {
 public:
  RidgeRegressor() = default;
  int num_features() const { return num_features_; }
  int degree() const { return degree_; }
  double lambda() const { return lambda_; }
  int output_dim() const { return int(weights_.cols()); }

  // Predicts rows × output_dim from features (only the first num_features columns are used).
  RowMatrix Predict(const Eigen::Ref<const RowMatrix>& features) const;

  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static RidgeRegressor Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);
  void Save(const std::filesystem::path& dir) const;  // model type "ridge_regressor"
  static RidgeRegressor Load(const std::filesystem::path& dir);

 private:
  friend struct RidgeSystem;
  int num_features_ = 0;
  int degree_ = 1;
  double lambda_ = 0;
  Eigen::RowVectorXd offset_;  // standardization of the expansion: (z − offset) ⊙ scale
  Eigen::RowVectorXd scale_;
  Eigen::MatrixXd weights_;    // expanded_dim × output_dim
  Eigen::RowVectorXd bias_;    // 1 × output_dim
};

// Fits with a fixed λ (no cross-validation). targets: rows × outputs (e.g. x, y in metres).
RidgeRegressor FitRidge(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                        int num_features, int degree, double lambda);

// Chooses λ by cross-validation, refits on all samples and reports the errors. Throws Error
// when there are too few samples for the folds or the shapes disagree.
RidgeRegressor TrainRegressor(const Eigen::Ref<const RowMatrix>& features, const Eigen::Ref<const RowMatrix>& targets,
                              const RegressionOptions& options, RegressionReport* report = nullptr);

// Euclidean distance per row between predictions and targets.
Eigen::VectorXd RowErrors(const Eigen::Ref<const RowMatrix>& predicted, const Eigen::Ref<const RowMatrix>& targets);
double Median(Eigen::VectorXd values);

}  // namespace slowmark::sfa
