// Support of an estimate (issue 22; docs/design.md §5 localize: "every estimate carries a support
// figure"): is this view like what the map was trained on?
//
// A landmark's regressor answers for any view, and far from the mapping path it answers near
// the positions it knows, as confidently as anywhere. The support model keeps the slow features
// (the regressor's input, unit variance each) and the positions of the landmark's mapping
// views. For a query view it finds the k nearest mapping views in slow-feature space and
// reports two figures:
//   distance_ratio  the mean distance to those k views over the reference distance: the
//                   `reference_quantile` of the same figure for the held-out views (blocks of
//                   the mapping run the regressor was validated on, measured against the
//                   training views alone). 1 = as far as that share of new views of the mapped
//                   area; larger = less like anything the map saw.
//   spread_m        the RMS distance of those k views' positions from their mean, m: large when
//                   the view resembles views from several places (an ambiguous landmark view).
//   appearance_ratio  the same ratio for the views themselves: each view shrunk to a 12 x 12
//                   grey thumbnail, normalized to zero mean and unit variance (so that a change
//                   of brightness or contrast alone does not count). SFA projects a view onto a
//                   few slow directions, and a view unlike every mapping view (a flat patch, a
//                   person in front of the landmark) can project next to mapping views; its
//                   thumbnail cannot. A view without contrast (flatter than one grey level)
//                   has no appearance to compare and gets no support (ratio 1000).
//   expected_error_m  the error to expect from this estimate, m: the held-out views' errors,
//                   calibrated against their ratio r = max(distance_ratio, appearance_ratio)
//                   (Calibration below). The fusion weighs each estimate by 1 / this figure,
//                   in place of ICIAP §3.3's one 1 / validation error per landmark: a landmark
//                   whose validation median is 1.5 m over a garden it half saw is still worth
//                   0.4 m where the view is like its mapping views, and worth nothing where not.
// An estimate is low-confidence when distance_ratio > max_distance_ratio, appearance_ratio >
// max_appearance_ratio or spread_m > max_spread_m (SupportThresholds). The support figure written to
// estimates.csv is 1 / the larger of the two ratios (1 = as like the mapping views as the
// reference held-out view; near 0 = unlike them).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sfa/linear_sfa.h"
#include "core/model_folder.h"

namespace slowmark {

// How the support model is fitted (`slowmark map`).
struct SupportOptions {
  int num_features = 16;            // slowest features compared (<= the network's outputs); max 8192
  int k = 5;                        // neighbours
  double reference_quantile = 0.9;  // of the held-out views' distance, in (0, 1]
  void Check() const;
};

// When an estimate is low-confidence (`slowmark localize`; not stored in the model).
struct SupportThresholds {
  // Chosen on development seeds of the small garden and sim18 (not the bench's): docs/localize.md.
  double max_distance_ratio = 0.8;    // above: low-confidence
  double max_appearance_ratio = 0.75; // above: low-confidence
  double max_spread_m = 1.0;          // m; above: low-confidence
  void Check() const;
};

// Expected error against the ratio r: the held-out views sorted by r and cut into up to
// kMaxBins bins of equal count (at least kMinPerBin views each); each bin gives a knot (median r,
// median error); the knots' errors are made non-decreasing in r (pool-adjacent-violators,
// weighted by count), and between knots the error is interpolated linearly, beyond them held
// at the end knot's.
class ErrorCalibration {
 public:
  static constexpr int kMaxBins = 8;
  static constexpr int kMinPerBin = 20;
  ErrorCalibration() = default;
  // One ratio and one error (m) per held-out view. Throws Error when they differ in length, are
  // empty, or hold a value that is not finite and >= 0.
  static ErrorCalibration Fit(const Eigen::VectorXd& ratios, const Eigen::VectorXd& errors_m);
  bool empty() const { return knots_.empty(); }
  double ExpectedError(double ratio) const;  // m; requires !empty()
  const std::vector<std::pair<double, double>>& knots() const { return knots_; }  // (r, m), r increasing
  // Throws Error when the knots are empty, their r not strictly increasing or a value not finite
  // and >= 0 (a damaged model.json); `where` names the file and field.
  static ErrorCalibration FromKnots(std::vector<std::pair<double, double>> knots, const std::string& where);

 private:
  std::vector<std::pair<double, double>> knots_;
};

struct Support {
  double expected_error_m = 0;  // m (ErrorCalibration), 0 = the model has none
  double distance_ratio = 0;    // mean k-NN distance of the slow features / the reference distance
  double appearance_ratio = 0;  // mean k-NN distance of the thumbnails / their reference distance
  double spread_m = 0;          // RMS spread of the feature neighbours' positions, m
  bool low_confidence = false;
  double Figure() const {
    const double r = std::max(distance_ratio, appearance_ratio);
    return r > 1e-3 ? 1.0 / r : 1e3;
  }
};

// The 12 x 12 thumbnail of each view (grey; zero mean, unit variance; a flat view gives zeros),
// one row of 144 per view.
sfa::RowMatrix ViewThumbnails(const std::vector<cv::Mat>& views);

class SupportModel {
 public:
  SupportModel() = default;
  bool empty() const { return features_.rows() == 0; }
  double reference_distance() const { return reference_distance_; }
  double appearance_reference_distance() const { return appearance_reference_; }
  long samples() const { return long(features_.rows()); }
  const SupportOptions& options() const { return options_; }

  // One Support per row of `features` (the regressor's input; only the first num_features
  // columns are used) and of `thumbnails` (ViewThumbnails of the same views). An empty model
  // gives full support.
  std::vector<Support> Evaluate(const Eigen::Ref<const sfa::RowMatrix>& features,
                                const Eigen::Ref<const sfa::RowMatrix>& thumbnails,
                                const SupportThresholds& thresholds = {}) const;

  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static SupportModel Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);

  // Fits on the mapping views' features, thumbnails and positions; `validation_mask` marks the
  // held-out views that calibrate the reference distances against the others, and
  // `held_out_errors` (m, one per held-out view in row order: the regressor's error there,
  // trained without them) calibrates the expected error. Every view is kept as a reference for
  // queries. Throws Error when either side of the mask is empty or the shapes disagree.
  static SupportModel Fit(const sfa::RowMatrix& features, const sfa::RowMatrix& thumbnails,
                          const sfa::RowMatrix& positions, const std::vector<bool>& validation_mask,
                          const Eigen::VectorXd& held_out_errors, const SupportOptions& options);
  const ErrorCalibration& calibration() const { return calibration_; }

 private:
  // Mean distance to the k nearest rows of `reference` and the neighbours' position spread,
  // for each query row.
  static void Neighbours(const sfa::RowMatrix& reference, const sfa::RowMatrix& reference_positions,
                         const Eigen::Ref<const sfa::RowMatrix>& queries, int k, Eigen::VectorXd* distance,
                         Eigen::VectorXd* spread);
  SupportOptions options_;
  sfa::RowMatrix features_;   // views x num_features
  sfa::RowMatrix positions_;  // views x 2, m
  sfa::RowMatrix thumbnails_;  // views x 144
  double reference_distance_ = 1, appearance_reference_ = 1;
  ErrorCalibration calibration_;
};

}  // namespace slowmark
