// The Fourier-SFA baseline on whole panoramas (ICIAP §4, after [9]): yaw-invariant row-wise
// DFT magnitudes of the panorama (sfa/fourier.h) -> a stack of SFA nodes (SFA -> quadratic
// expansion -> SFA, as in the landmark networks' nodes) -> ridge regression to (x, y).
#pragma once

#include <filesystem>
#include <vector>

#include "localize/estimator.h"
#include "sfa/fourier.h"
#include "sfa/sfa_node.h"

namespace slowmark {

struct FourierSfaOptions {
  sfa::FourierOptions fourier = DefaultFourier();
  std::vector<sfa::SfaNodeOptions> nodes = DefaultNodes();  // applied in order
  std::vector<sfa::RegressionOptions> regression = DefaultRegressions();  // candidates (estimator.h)
  void Check() const;
  static sfa::FourierOptions DefaultFourier();          // 8 frequencies on 30 resampled grey rows
  // 240 -> SFA 16 -> quad (152) -> 16; 16 -> quad -> 16; training noise 0.01 on both expansions.
  static std::vector<sfa::SfaNodeOptions> DefaultNodes();
  // The landmark estimators' candidates (landmark_sfa.h): 16 cubic, 16 quadratic, 8 quadratic.
  static std::vector<sfa::RegressionOptions> DefaultRegressions();
  // These defaults were chosen with bench/fourier_sfa_tuning on sim18 (6000 random mapping
  // frames, the 0.5 m test grid): test median 1.13 m, against 2.78 m for the first defaults
  // (8 features, quadratic, noise 0.05, 12 outputs); see docs/results/sfa_tuning.md.
};

class FourierSfaEstimator {
 public:
  FourierSfaEstimator() = default;
  FourierSfaEstimator(FourierSfaOptions options, std::vector<sfa::SfaNode> nodes, sfa::RidgeRegressor regressor);

  RowMatrix Features(const std::vector<cv::Mat>& panoramas) const;  // Fourier features, one row each
  RowMatrix SlowFeatures(const RowMatrix& fourier) const;           // through the node stack
  RowMatrix Predict(const std::vector<cv::Mat>& panoramas) const;   // rows of (x, y), m
  RowMatrix PredictFromFeatures(const RowMatrix& fourier) const;

  void Save(const std::filesystem::path& dir) const;  // model type "fourier_sfa_estimator"
  static FourierSfaEstimator Load(const std::filesystem::path& dir);
  const FourierSfaOptions& options() const { return options_; }

 private:
  FourierSfaOptions options_;
  std::vector<sfa::SfaNode> nodes_;
  sfa::RidgeRegressor regressor_;
  AreaBounds bounds_;  // predictions are clamped to the mapped area
 public:
  void set_bounds(const AreaBounds& b) { bounds_ = b; }
  const AreaBounds& bounds() const { return bounds_; }
};

// Trains on the Fourier features of the mapping panoramas (one row per frame; `frames` are
// their frame ids, in order; `targets` their truth (x, y)); the validation mask holds out
// blocks for the reported validation error.
FourierSfaEstimator TrainFourierSfa(const RowMatrix& fourier, const std::vector<long>& frames,
                                    const RowMatrix& targets, const std::vector<bool>& validation_mask,
                                    const FourierSfaOptions& options, EstimatorReport* report);

}  // namespace slowmark
