// Per-landmark position estimators (ICIAP §3.3): a hierarchical SFA network learns slow
// features from one landmark's 120 x 120 views without supervision; a ridge regressor maps
// them to the robot's (x, y). Each estimator's validation error (held-out blocks of the
// mapping recording) sets its fusion weight.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/light_jitter.h"
#include "landmarks/views.h"
#include "localize/estimator.h"
#include "localize/landmark_geometry.h"
#include "localize/support.h"
#include "sfa/hierarchy.h"

namespace slowmark {

// How each view is normalized before the network (issue 22, "Light"; docs/localize.md).
enum class ViewNormalization {
  kNone,    // as cut
  kGlobal,  // NormalizeView: the view's brightness and contrast
  kLocal,   // LocalContrastView: the contrast around each pixel
};
// "none", "global", "local" (model.json's `view_normalization`).
std::string ViewNormalizationName(ViewNormalization n);
// The inverse of ViewNormalizationName; throws Error naming `where` for any other text.
ViewNormalization ParseViewNormalization(const std::string& name, const std::string& where);

struct LandmarkSfaOptions {
  sfa::HierarchyOptions network;  // the default network of sfa/hierarchy.h on kViewSide x kViewSide grey views
  std::vector<sfa::RegressionOptions> regression = DefaultRegressions();  // candidates (estimator.h)
  // kNN regressors tried in a mean with the kept ridge regressor (FitAndValidate), each kept
  // only if it lowers the held-out median. Empty: ridge alone (the paper's regression).
  std::vector<sfa::KnnOptions> knn = DefaultKnn();
  // Expansion degrees tried for the network's top layer (the layers below are trained once and
  // shared); which network is kept: see view_normalizations. The quadratic top layer (32 -> 560 dimensions) overfits a few thousand views: on
  // sim18 with oracle boxes a linear one halved the shed window's error and improved the gate's
  // while the door's got worse, and on a 1500-frame border run it cut the validation medians
  // from 2.4-5.0 to 0.5-1.0 m (docs/results/sfa_tuning.md). Empty: the network's own degree.
  std::vector<int> top_degrees = {2, 1};
  // Each view's brightness and contrast normalized before the network (NormalizeView), tried
  // without and with. Of the (normalization, top layer) networks the one with the lowest
  // validation median is kept (with light_robust: the lowest worse of the validation median and
  // the relit validation median, RelitView). On sim18 with oracle boxes normalization helped two
  // of three landmarks and hurt the third, and the held-out blocks told which; under another
  // light than the mapping run's it halved the border-run errors, which the held-out blocks
  // (same light) cannot see (docs/results/sfa_tuning.md). Each entry trains one network.
  std::vector<ViewNormalization> view_normalizations = {ViewNormalization::kNone, ViewNormalization::kGlobal};
  // px on the kViewSide view (0.5..30): the Gaussian of LocalContrastView, for kLocal.
  double local_contrast_sigma = 4;
  // Choose the network by the worse of the held-out median and the relit held-out median, for
  // tests under other light. Off by default: on sim18 (same light in mapping and test) it
  // picked normalized views for all three landmarks and the fused median rose 0.75 -> 0.89 m
  // (docs/results/localize_table1.md); `slowmark map --light-robust`.
  bool light_robust = false;
  // Teach the network that light is not place (issue 22, "Light"): every training sequence
  // v1, v2, ... becomes v1, J(v1), v2, J(v2), ..., where J is a random change of light
  // (LightJitter: a smooth gain field over the view, as shade moving, and a gamma change). SFA
  // minimizes the change between neighbours in a sequence, so features that follow the light
  // are the fastest and are dropped. Seeded (light_jitter_seed). `slowmark map --light-jitter`.
  bool light_jitter = true;
  // With light_jitter, half of the jittered copies also get an occluder (OccluderJitter): a
  // person or a moved chair in front of the landmark is not a change of place either.
  bool occluder_jitter = false;
  // Teach the network that the detector's box is not exact (issue 22, "Light"): each jittered
  // copy is also cut as from a box shifted by up to this share of its side and scaled by up to
  // exp(±this) in each direction (CropJitter). The detector's test boxes differ from the truth
  // by about 6 % in height and up to 25 % in width (sim18); 0: off. `slowmark map --crop-jitter`.
  double crop_jitter = 0;
  std::uint64_t light_jitter_seed = 1;
  long min_views = 50;                 // fewer detected views than this: the landmark cannot be mapped (max 1000000)
  SupportOptions support;              // is a test view like the mapping views (localize/support.h)
  void Check() const;
  // Candidates, the best on the held-out blocks is kept: all 16 slow features cubic, 16
  // quadratic, the slowest 8 quadratic; λ by cross-validation for each.
  static std::vector<sfa::RegressionOptions> DefaultRegressions();
  // The 16 slowest features with 3, 5 or 10 neighbours (bench/regressor_variants on the
  // demo garden: docs/results/sfa_tuning.md; on sim18's Table 1 the landmarks kept k = 3, 3
  // and 10: docs/results/localize_table1.md).
  static std::vector<sfa::KnnOptions> DefaultKnn();
  // Both chosen with bench/landmark_sfa_tuning (views at the truth boxes, sim18, 6000 random
  // mapping frames, the 0.5 m test grid): test medians 1.00 / 0.95 / 2.55 m for the three
  // landmarks against 2.77 / 4.35 / 2.17 m with 8 quadratic features and noise 0.05
  // (docs/results/sfa_tuning.md).
};

class LandmarkSfaEstimator {
 public:
  LandmarkSfaEstimator() = default;
  LandmarkSfaEstimator(int landmark, double view_w, double view_h, sfa::HierarchicalNetwork network,
                       PositionRegressor regressor);
  int landmark() const { return landmark_; }
  double view_w() const { return view_w_; }
  double view_h() const { return view_h_; }
  int view_size() const { return network_.options().input_width; }
  bool colour() const { return network_.options().input_channels == 3; }
  ViewNormalization view_normalization() const { return normalization_; }
  double local_contrast_sigma() const { return local_contrast_sigma_; }
  // `sigma`: px, LocalContrastView's Gaussian (used by kLocal only).
  void set_view_normalization(ViewNormalization n, double sigma = 4) {
    normalization_ = n;
    local_contrast_sigma_ = sigma;
  }
  // Rows of (x, y), m, one per view.
  RowMatrix Predict(const std::vector<cv::Mat>& views, int threads = 0) const;
  // Predict, with each view's support (localize/support.h) in *support (full support when
  // the model has no support model: models written before it).
  RowMatrix Predict(const std::vector<cv::Mat>& views, std::vector<Support>* support,
                    const SupportThresholds& thresholds = {}, int threads = 0) const;
  // The network's slow features of each view (after the estimator's view normalization): the
  // regressor's input, one row per view.
  RowMatrix Features(const std::vector<cv::Mat>& views, int threads = 0) const;
  const PositionRegressor& regressor() const { return regressor_; }

  void Save(const std::filesystem::path& dir) const;  // model type "landmark_sfa_estimator"
  static LandmarkSfaEstimator Load(const std::filesystem::path& dir);

 private:
  int landmark_ = 0;
  double view_w_ = 0, view_h_ = 0;  // crop box of the views, px
  sfa::HierarchicalNetwork network_;
  PositionRegressor regressor_;
  AreaBounds bounds_;  // predictions are clamped to the mapped area
  ViewNormalization normalization_ = ViewNormalization::kNone;  // before the network
  double local_contrast_sigma_ = 4;  // px, for kLocal
 public:
  void set_bounds(const AreaBounds& b) { bounds_ = b; }
  const AreaBounds& bounds() const { return bounds_; }
  void set_support(SupportModel s) { support_ = std::move(s); }
  const SupportModel& support() const { return support_; }
  // Where the landmark is and how large it looks (localize/landmark_geometry.h); nullopt when
  // the mapping views did not fix it, and in models written before it.
  void set_geometry(std::optional<LandmarkGeometry> g) { geometry_ = g; }
  const std::optional<LandmarkGeometry>& geometry() const { return geometry_; }

 private:
  SupportModel support_;  // empty in models written before it
  std::optional<LandmarkGeometry> geometry_;
};

// A view with its brightness and contrast normalized: 8-bit, per channel 128 + 40·(v − mean) /
// std (saturated; std at least 1 grey level). Makes the slow features less dependent on the
// light of the day (a landmark SFA network otherwise sees a darker evening view as another place).
cv::Mat NormalizeView(const cv::Mat& view);

// Local contrast normalization (per channel, float): d = v − G_σ * v, then
// 128 + 40 · d / max(sqrt(G_σ * d²), the view's mean of that, 1 grey level), 8-bit saturated;
// σ in px (mirrored borders). A light that changes smoothly over the view (an overcast sky's flat
// light instead of sun and shade, a brighter or darker sky above a door) cancels, and flat areas
// (sky, a plain wall) become 128 whatever their brightness; edges and texture stay. Jarrett et
// al., "What is the best multi-stage architecture for object recognition?", ICCV 2009.
cv::Mat LocalContrastView(const cv::Mat& view, double sigma);

// The view as `n` normalizes it (kNone: the same Mat).
cv::Mat NormalizedView(const cv::Mat& view, ViewNormalization n, double sigma);

// The view under another light, for choosing a network that holds up when the light changes:
// 0.7 · 255 · (v / 255)^1.5 per channel (darker, and a gamma change that NormalizeView does not
// undo). Every estimator reports the held-out median of its relit views; with
// LandmarkSfaOptions::light_robust the choice among networks minimizes the worse of that and
// the held-out median (the mapping run has one light: the held-out blocks alone cannot tell a
// network that only works in it).
cv::Mat RelitView(const cv::Mat& view);

// An occluder for LandmarkSfaOptions::occluder_jitter: a vertical band (20-40 % of the width,
// the lower 40-100 % of the height) at a random column, filled with a flat random colour and
// noise. Deterministic for a seed.
cv::Mat OccluderJitter(const cv::Mat& view, std::uint64_t seed);

// The view as if cut from another box, for LandmarkSfaOptions::crop_jitter: shifted by up to
// `share` of its side in x and in y and scaled by exp(u), u uniform in [-share, share], in each
// direction independently, about its centre (replicated borders). Deterministic for a seed;
// share 0 gives the view unchanged.
cv::Mat CropJitter(const cv::Mat& view, double share, std::uint64_t seed);

// The "area_m" field of an estimator's model.json (shared by the estimator types).
AreaBounds ReadArea(const ModelReader& reader);

// The regression candidates both estimator types try by default (see DefaultRegressions).
std::vector<sfa::RegressionOptions> RegressionCandidates();

// Trains on one landmark's view stream; `targets` are the truth (x, y) of each view's frame;
// `validation_mask` marks held-out views. Throws Error when there are too few views.
LandmarkSfaEstimator TrainLandmarkSfa(const ViewStream& stream, const RowMatrix& targets,
                                      const std::vector<bool>& validation_mask, const LandmarkSfaOptions& options,
                                      EstimatorReport* report);

}  // namespace slowmark
