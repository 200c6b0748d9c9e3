// A linear SVM trained by dual coordinate descent (Hsieh, Chang, Lin, Keerthi, Sundararajan,
// "A Dual Coordinate Descent Method for Large-scale Linear SVM", ICML 2008 — LIBLINEAR's
// L2-regularized L1-loss solver), for the landmark detector's HOG windows.
//
// Why not cv::ml::SVM: its libsvm solver is quadratic in the number of samples even for the
// linear kernel; hard negative mining retrains on tens of thousands of HOG windows several
// times, which DCD does in about a second (docs/landmarks.md has the measurement).
//
// Minimizes ½‖w‖² + Σ_i C_i max(0, 1 − y_i (w·x_i + b)), with the bias as a constant feature
// of value `bias_feature` (so it is lightly regularized, as in LIBLINEAR).
#pragma once

#include <cstdint>
#include <vector>

#include "core/option_fields.h"

namespace slowmark {

struct LinearSvmOptions {
  double c = 0.05;               // C for negatives (weight per sample)
  double positive_weight = 0;    // C multiplier for positives (0 = balance: n_neg / n_pos)
  int max_epochs = 60;           // passes over the data (max 1000000)
  double tolerance = 0.01;       // stop when the projected-gradient spread falls below this
  double bias_feature = 1.0;     // constant feature value that carries the bias
  std::uint64_t random_seed = 1; // order of the coordinate passes
  void Check() const;
};

// Every field of LinearSvmOptions, once, by its name in a model's JSON: f(name, field) for each
// (O is LinearSvmOptions or const LinearSvmOptions). The detector's model.json is written and read
// through it (landmarks/detector_io.cpp).
template <typename O, typename F, ForOptions<O, LinearSvmOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("c", o.c);
  f("positive_weight", o.positive_weight);
  f("max_epochs", o.max_epochs);
  f("tolerance", o.tolerance);
  f("bias_feature", o.bias_feature);
  f("random_seed", o.random_seed);
}

struct LinearSvm {
  std::vector<float> w;  // weights, one per feature
  float b = 0;           // bias
  int epochs = 0;        // passes run
  double Score(const float* x) const;
};

// x: n samples × dims (row-major), y: +1 / -1 per sample.
LinearSvm TrainLinearSvm(const std::vector<float>& x, int dims, const std::vector<int>& y,
                         const LinearSvmOptions& options);

}  // namespace slowmark
