// Shared steps of every SFA position estimator (landmark SFA, Fourier-SFA): training
// sequences from per-frame samples, and a ridge regressor to (x, y) fitted on the training
// samples and validated on the held-out ones (ICIAP §3.3).
#pragma once

#include <string>
#include <vector>

#include "sfa/knn_regressor.h"
#include "sfa/regression.h"

namespace slowmark {

using RowMatrix = sfa::RowMatrix;

struct EstimatorReport {
  long train_samples = 0, validation_samples = 0;
  double train_median = 0;       // m
  double validation_median = 0;  // m, on the held-out blocks
  double validation_mean = 0;    // m
  double lambda = 0;             // chosen ridge strength
  int num_features = 0;          // chosen regression candidate: slow features used
  int degree = 0;                // and their expansion degree
  int top_degree = 0;            // landmark SFA: the chosen expansion degree of the network's top layer (0: n/a)
  std::string view_normalization = "none";  // landmark SFA: how the views were normalized (ViewNormalizationName)
  double relit_validation_median = 0;  // landmark SFA: m, the held-out views under another light (RelitView)
  int knn_k = 0;                 // the kNN regressor averaged in: neighbours (0: ridge alone)
  int knn_features = 0;          // and slow features used
  double constant_validation_median = 0;  // m: the held-out median of always answering the training views' mean position
};

// The held-out median error of the constant guess: always answering the mean of the training
// rows' targets (m). A regressor no better than about half of it cannot help the fusion.
double ConstantGuessMedian(const RowMatrix& targets, const std::vector<bool>& validation_mask);

// The regressor of an SFA position estimator: the ridge regressor, or, when a kNN regressor is
// present, the mean of the two predictions (the global cubic fit and the local neighbours err
// in different places: on the demo garden the mean beat both, docs/results/sfa_tuning.md).
class PositionRegressor {
 public:
  PositionRegressor() = default;
  explicit PositionRegressor(sfa::RidgeRegressor ridge, sfa::KnnRegressor knn = {})
      : ridge_(std::move(ridge)), knn_(std::move(knn)) {}
  const sfa::RidgeRegressor& ridge() const { return ridge_; }
  const sfa::KnnRegressor& knn() const { return knn_; }  // empty(): ridge alone
  RowMatrix Predict(const Eigen::Ref<const RowMatrix>& features) const;
  // Fields "regressor" (and "regressor_knn" when present) of `meta`, matrices under the
  // prefixes "regressor." and "regressor_knn.". Models written before the kNN have no
  // "regressor_knn" field and load as ridge alone.
  void Write(ModelWriter& writer, nlohmann::json* meta) const;
  static PositionRegressor Read(const ModelReader& reader, const nlohmann::json& meta);

 private:
  sfa::RidgeRegressor ridge_;
  sfa::KnnRegressor knn_;
};

// The mapped area: the bounding box of the training targets grown by `margin` metres.
// Estimators clamp their predictions to it — a regressor extrapolating a never-seen view to
// a point outside the garden is always wrong.
struct AreaBounds {
  double min_x = -1e9, min_y = -1e9, max_x = 1e9, max_y = 1e9;  // m
  static AreaBounds Of(const RowMatrix& targets, double margin = 0.5);
  void Clamp(RowMatrix* xy) const;
};

// Rows of `samples` whose mask entry equals `keep`.
RowMatrix SelectRows(const RowMatrix& samples, const std::vector<bool>& mask, bool keep);

// Training sequences: rows with mask == false, split wherever the frame ids are not
// consecutive or a held-out block interrupts them. Sequences shorter than 2 are dropped.
std::vector<RowMatrix> TrainingSequences(const RowMatrix& samples, const std::vector<long>& frames,
                                         const std::vector<bool>& validation_mask);

// Fits each ridge candidate on rows with mask == false (λ by cross-validation among them), keeps
// the candidate with the smallest median error on rows with mask == true, then tries the mean
// of that ridge regressor and each kNN candidate (knn_candidates, possibly none) the same way
// and keeps a kNN only if the mean beats the ridge regressor alone on the held-out rows. The
// held-out median of what was kept is reported; the kept regressor is refitted on all rows
// (the returned model; the features' network never saw the held-out rows, the final
// regressor does). Choosing among a few candidates on the held-out rows makes the reported
// error slightly optimistic; refitting makes it slightly pessimistic. Candidates matter
// because the best expansion depends on the amount of data: a cubic expansion of 16 slow
// features wins with thousands of views and overfits with a hundred
// (docs/results/sfa_tuning.md). With `held_out_errors`, the kept candidate's error on each
// held-out row (m, in row order; before the refit), which calibrates the support model's
// expected error (localize/support.h). Throws Error when either side has too few samples or
// there is no ridge candidate.
PositionRegressor FitAndValidate(const RowMatrix& features, const RowMatrix& targets,
                                 const std::vector<bool>& validation_mask,
                                 const std::vector<sfa::RegressionOptions>& candidates,
                                 const std::vector<sfa::KnnOptions>& knn_candidates, EstimatorReport* report,
                                 Eigen::VectorXd* held_out_errors = nullptr);

}  // namespace slowmark
