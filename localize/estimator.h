// Shared steps of every SFA position estimator (landmark SFA, Fourier-SFA): training
// sequences from per-frame samples, and a ridge regressor to (x, y) fitted on the training
// samples and validated on the held-out ones (ICIAP §3.3).
#pragma once

#include <vector>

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
  bool normalized_views = false; // landmark SFA: the views' brightness and contrast normalized
  double relit_validation_median = 0;  // landmark SFA: m, the held-out views under another light (RelitView)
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

// Fits each candidate on rows with mask == false (λ by cross-validation among them), keeps
// the candidate with the smallest median error on rows with mask == true and reports that
// error, then refits the kept candidate on all rows at its λ (the returned model; the
// features' network never saw the held-out rows, the final regressor does). Choosing among a
// few candidates on the held-out rows makes the reported error slightly optimistic; refitting
// makes it slightly pessimistic. Candidates matter because the best expansion depends on the
// amount of data: a cubic expansion of 16 slow features wins with thousands of views and
// overfits with a hundred (docs/results/sfa_tuning.md). Throws Error when either side has too
// few samples or there is no candidate.
sfa::RidgeRegressor FitAndValidate(const RowMatrix& features, const RowMatrix& targets,
                                   const std::vector<bool>& validation_mask,
                                   const std::vector<sfa::RegressionOptions>& candidates, EstimatorReport* report);

}  // namespace slowmark
