// Semantic hashing (ICRA 2010 §III-C; Salakhutdinov & Hinton, "Semantic hashing", 2009;
// Hinton & Salakhutdinov, Science 2006): a deep belief network of RBMs maps a descriptor to a
// K-bit code.
//
// Architecture: standardized descriptor (zero mean, unit variance per dimension)
//   → RBM 1 with Gaussian visible units (unit variance) and logistic hidden units
//   → RBM 2 … → the top RBM with K logistic code units.
// Pre-training: greedy, layer by layer, contrastive divergence CD-k with momentum and L2
//   weight decay; the next layer trains on the hidden probabilities of the one below.
// Fine-tuning objective (documented per the issue): the DBN is unrolled into a deep
//   autoencoder (encoder = the RBMs' recognition weights, decoder = their transposes, untied
//   after initialization; logistic units, linear output) and trained by back-propagation to
//   minimize the mean squared reconstruction error of the standardized descriptor,
//       L = 1/(2N) Σ_n ||x_n − x̂_n||² + (λ/2) Σ ||W||²,
//   while Gaussian noise N(0, code_noise²) is added to the code layer's inputs. The noise
//   forces the code units towards 0 or 1 (a unit near 0.5 cannot carry information through
//   the noise), which is what makes thresholding them lose little (semantic hashing §3).
//   Optimizer: Adam on mini-batches.
// Codes: the code layer's deterministic activations thresholded at their per-bit medians over
//   the training set (each bit splits the training images in half, §III-C).
// K = 32 by default; 8..64 are allowed.
#pragma once

#include <vector>

#include "localize/binary/binary_code.h"

namespace slowmark::binary {

struct RbmOptions {
  int epochs = 30;                 // passes over the data (max 1000000)
  int batch_size = 100;            // samples per mini-batch (max 1000000)
  int cd_k = 1;                    // Gibbs steps of contrastive divergence (max 1000)
  double learning_rate = 0.05;     // per mini-batch, on the mean gradient
  double initial_momentum = 0.5;   // momentum for the first momentum_epochs epochs
  double final_momentum = 0.9;     // momentum afterwards
  int momentum_epochs = 5;         // epochs at initial_momentum (max 1000000)
  double weight_decay = 2e-4;      // L2 coefficient on the weights
  uint64_t random_seed = 1;        // initialization, batch order, Gibbs sampling
  void Check() const;
};

// One restricted Boltzmann machine. Rows of the matrices below are samples.
struct Rbm {
  Eigen::MatrixXd weights;          // visible × hidden
  Eigen::RowVectorXd visible_bias;  // 1 × visible
  Eigen::RowVectorXd hidden_bias;   // 1 × hidden
  bool gaussian_visible = false;    // unit-variance Gaussian visible units, else logistic

  Eigen::MatrixXd HiddenProbabilities(const Eigen::MatrixXd& visible) const;
  Eigen::MatrixXd VisibleMeans(const Eigen::MatrixXd& hidden) const;
  // Mean squared error per element of one deterministic up-down pass (v → p(h) → E[v|p(h)]).
  double ReconstructionError(const Eigen::MatrixXd& visible) const;
};

// Trains an RBM with CD-k; `errors` (optional) receives ReconstructionError(data) after every
// epoch (index 0 = before training).
Rbm TrainRbm(const Eigen::MatrixXd& data, int hidden, bool gaussian_visible,
             const RbmOptions& options, std::vector<double>* errors = nullptr);

struct FineTuneOptions {
  int epochs = 30;                 // 0 = no fine-tuning (pre-trained DBN only)
  int batch_size = 100;            // samples per mini-batch
  double learning_rate = 1e-3;     // Adam step size
  double code_noise = 2.0;         // standard deviation of the noise on the code layer's inputs
  double weight_decay = 1e-5;      // λ, L2 on the weights
  uint64_t random_seed = 2;        // batch order and noise
  void Check() const;
};

struct SemanticHashingOptions {
  int bits = 32;                          // K, 8..64
  std::vector<int> hidden = {256, 128};   // hidden layer sizes between the input and the code
  RbmOptions gaussian_rbm = [] { RbmOptions o; o.learning_rate = 0.002; return o; }();  // first layer
  RbmOptions binary_rbm;                  // the other layers
  FineTuneOptions fine_tune;
  void Check() const;
};

struct SemanticHashingReport {
  std::vector<std::vector<double>> pretrain_errors;  // per RBM, per epoch (0 = before)
  std::vector<double> fine_tune_loss;                 // reconstruction MSE per epoch (0 = before)
};

class SemanticHasher : public CodeEncoder {
 public:
  static SemanticHasher Train(const Eigen::MatrixXd& descriptors,
                              const SemanticHashingOptions& options,
                              SemanticHashingReport* report = nullptr);
  static SemanticHasher Read(const ModelReader& reader, const std::string& prefix);

  std::string kind() const override { return "semantic"; }
  int bits() const override { return int(thresholds_.size()); }
  int input_dimension() const override { return int(mean_.size()); }
  Code Encode(const Eigen::VectorXd& descriptor) const override;
  void Write(ModelWriter& writer, const std::string& prefix) const override;
  long ParameterBytes() const override;

  // Code-layer activations (rows = descriptors), deterministic.
  Eigen::MatrixXd CodeActivations(const Eigen::MatrixXd& descriptors) const;
  // Mean squared reconstruction error of the autoencoder on standardized descriptors.
  double ReconstructionError(const Eigen::MatrixXd& descriptors) const;

  struct Layer {
    Eigen::MatrixXd weights;   // in × out
    Eigen::RowVectorXd bias;   // 1 × out
    bool linear = false;       // identity instead of the logistic function
  };

 private:
  Eigen::MatrixXd Standardize(const Eigen::MatrixXd& descriptors) const;

  Eigen::RowVectorXd mean_, inv_std_;
  std::vector<Layer> encoder_, decoder_;
  Eigen::RowVectorXd thresholds_;  // per bit, on the code activations
};

}  // namespace slowmark::binary
