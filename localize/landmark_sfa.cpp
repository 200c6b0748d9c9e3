#include "localize/landmark_sfa.h"

#include <cmath>
#include <cstdio>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "core/model_folder.h"
#include "sfa/regression.h"

namespace slowmark {

std::vector<sfa::RegressionOptions> RegressionCandidates() {
  std::vector<sfa::RegressionOptions> out;
  for (const auto& [features, degree] : std::vector<std::pair<int, int>>{{16, 3}, {16, 2}, {8, 2}}) {
    sfa::RegressionOptions r;
    r.num_features = features;
    r.degree = degree;
    out.push_back(r);
  }
  return out;
}

std::vector<sfa::RegressionOptions> LandmarkSfaOptions::DefaultRegressions() { return RegressionCandidates(); }

std::vector<sfa::KnnOptions> LandmarkSfaOptions::DefaultKnn() {
  std::vector<sfa::KnnOptions> out;
  for (int k : {3, 5, 10}) {
    sfa::KnnOptions o;
    o.num_features = 16;
    o.k = k;
    out.push_back(o);
  }
  return out;
}

void LandmarkSfaOptions::Check() const {
  network.Check();
  if (regression.empty()) throw UsageError("LandmarkSfaOptions.regression: needs at least one candidate");
  for (const auto& r : regression) r.Check();
  for (const auto& k : knn) k.Check();
  support.Check();
  CheckOption(min_views >= 10 && min_views <= kMaxFrames, "LandmarkSfaOptions", "min_views",
              "must be 10..1000000", min_views);
  if (view_normalizations.empty()) throw UsageError("LandmarkSfaOptions.view_normalizations: needs at least one entry");
  CheckOption(local_contrast_sigma >= 0.5 && local_contrast_sigma <= 30, "LandmarkSfaOptions", "local_contrast_sigma",
              "must be 0.5..30 px", local_contrast_sigma);
  for (int d : top_degrees) CheckOption(d >= 1 && d <= 3, "LandmarkSfaOptions", "top_degrees", "must be 1..3", d);
  CheckOption(crop_jitter >= 0 && crop_jitter <= 0.5, "LandmarkSfaOptions", "crop_jitter", "must be 0..0.5", crop_jitter);
}

LandmarkSfaEstimator::LandmarkSfaEstimator(int landmark, double view_w, double view_h, sfa::HierarchicalNetwork network,
                                           PositionRegressor regressor)
    : landmark_(landmark), view_w_(view_w), view_h_(view_h), network_(std::move(network)), regressor_(std::move(regressor)) {}

cv::Mat NormalizeView(const cv::Mat& view) {
  std::vector<cv::Mat> channels;
  cv::split(view, channels);
  for (cv::Mat& c : channels) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(c, mean, stddev);
    const double scale = 40.0 / std::max(stddev[0], 1.0);
    c.convertTo(c, CV_8U, scale, 128 - scale * mean[0]);
  }
  cv::Mat out;
  cv::merge(channels, out);
  return out;
}

cv::Mat LocalContrastView(const cv::Mat& view, double sigma) {
  std::vector<cv::Mat> channels;
  cv::split(view, channels);
  cv::Mat f, mean, d, var, sd;
  for (cv::Mat& c : channels) {
    c.convertTo(f, CV_32F);
    cv::GaussianBlur(f, mean, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
    cv::subtract(f, mean, d);
    cv::GaussianBlur(d.mul(d), var, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
    cv::sqrt(var, sd);
    cv::max(sd, std::max(cv::mean(sd)[0], 1.0), sd);
    cv::divide(d, sd, d);
    d.convertTo(c, CV_8U, 40, 128);
  }
  cv::Mat out;
  cv::merge(channels, out);
  return out;
}

cv::Mat NormalizedView(const cv::Mat& view, ViewNormalization n, double sigma) {
  switch (n) {
    case ViewNormalization::kGlobal: return NormalizeView(view);
    case ViewNormalization::kLocal: return LocalContrastView(view, sigma);
    case ViewNormalization::kNone: break;
  }
  return view;
}

std::string ViewNormalizationName(ViewNormalization n) {
  switch (n) {
    case ViewNormalization::kGlobal: return "global";
    case ViewNormalization::kLocal: return "local";
    case ViewNormalization::kNone: break;
  }
  return "none";
}

ViewNormalization ParseViewNormalization(const std::string& name, const std::string& where) {
  for (ViewNormalization n : {ViewNormalization::kNone, ViewNormalization::kGlobal, ViewNormalization::kLocal})
    if (name == ViewNormalizationName(n)) return n;
  throw Error(where + ": expected none, global or local, got '" + name + "'");
}

namespace {

// How the views of one network are normalized: the mode and LocalContrastView's sigma (px).
struct Normalization {
  ViewNormalization mode = ViewNormalization::kNone;
  double sigma = 4;
  cv::Mat Apply(const cv::Mat& view) const { return NormalizedView(view, mode, sigma); }
};

std::vector<cv::Mat> NormalizedViews(const std::vector<cv::Mat>& views, const Normalization& n) {
  if (n.mode == ViewNormalization::kNone) return views;
  std::vector<cv::Mat> out(views.size());
  cv::parallel_for_(cv::Range(0, int(views.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) out[size_t(i)] = n.Apply(views[size_t(i)]);
  });
  return out;
}

// How the copies after each training view are made (LandmarkSfaOptions' jitters).
struct JitterOptions {
  bool light = false;
  bool occlude = false;
  double crop = 0;
  std::uint64_t seed = 1;
  bool any() const { return light || crop > 0; }
};

// Training sequences: the stream's sequences of `views` (the stream's views or their
// normalized copies), cut where a held-out block starts or ends. With a jitter, each view is
// followed by a copy cut from another box (CropJitter) under another light (LightJitter of the
// stream's view, normalized like the rest; for local contrast, LightJitter of the normalized view).
std::vector<std::vector<cv::Mat>> TrainingViewSequences(const ViewStream& stream, const std::vector<cv::Mat>& views,
                                                        const std::vector<bool>& mask, const JitterOptions& jitter,
                                                        const Normalization& normalize) {
  std::vector<std::vector<cv::Mat>> sequences;
  for (size_t i = 0; i < views.size(); ++i) {
    if (mask[i]) continue;
    const bool start = i == 0 || mask[i - 1] || stream.sequences[i] != stream.sequences[i - 1];
    if (start || sequences.empty()) sequences.emplace_back();
    sequences.back().push_back(views[i]);
    if (!jitter.any()) continue;
    // The local contrast view cancels most of LightJitter's smooth gain field: its copy is
    // jittered after the normalization, so that the network still sees the light change.
    const bool after = normalize.mode == ViewNormalization::kLocal;
    cv::Mat j = CropJitter(after ? views[i] : stream.views[i], jitter.crop, jitter.seed * 1000037 + i);
    if (jitter.light) j = LightJitter(j, jitter.seed * 1000003 + i);
    if (jitter.light && jitter.occlude && i % 2 == 1) j = OccluderJitter(j, jitter.seed * 1000033 + i);
    sequences.back().push_back(after ? j : normalize.Apply(j));
  }
  return sequences;
}

// The held-out views under another light (RelitView), through the network (after
// `normalize`) and the regressor: their median error, m.
double RelitValidationMedian(const sfa::HierarchicalNetwork& network, const PositionRegressor& reg,
                             const std::vector<cv::Mat>& views, const RowMatrix& targets, const std::vector<bool>& mask,
                             const Normalization& normalize) {
  std::vector<cv::Mat> relit;
  std::vector<Eigen::Index> rows;
  for (size_t i = 0; i < views.size(); ++i) {
    if (!mask[i]) continue;
    relit.push_back(normalize.Apply(RelitView(views[i])));
    rows.push_back(Eigen::Index(i));
  }
  if (relit.empty()) return 0;
  RowMatrix xy = reg.Predict(network.Execute(relit));
  RowMatrix truth(Eigen::Index(rows.size()), 2);
  for (size_t k = 0; k < rows.size(); ++k) truth.row(Eigen::Index(k)) = targets.row(rows[k]);
  return sfa::Median(sfa::RowErrors(xy, truth));
}

// What the choice of network minimizes: the held-out median, or with light_robust the worse of
// it and the relit one.
double SelectionError(const EstimatorReport& r, bool light_robust) {
  return light_robust ? std::max(r.validation_median, r.relit_validation_median) : r.validation_median;
}

}  // namespace

cv::Mat OccluderJitter(const cv::Mat& view, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat out = view.clone();
  const int w = std::max(1, int(view.cols * rng.uniform(0.2, 0.4)));
  const int h = std::max(1, int(view.rows * rng.uniform(0.4, 1.0)));
  const int x = rng.uniform(0, std::max(1, view.cols - w));
  cv::Mat band = out(cv::Rect(x, view.rows - h, w, h));
  cv::Mat noise(band.size(), band.type());
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(12));
  band.setTo(cv::Scalar(rng.uniform(20, 235), rng.uniform(20, 235), rng.uniform(20, 235)));
  band += noise;
  return out;
}

cv::Mat CropJitter(const cv::Mat& view, double share, std::uint64_t seed) {
  if (!(share > 0)) return view;
  cv::RNG rng(seed);
  const double sx = std::exp(rng.uniform(-share, share)), sy = std::exp(rng.uniform(-share, share));
  const double dx = rng.uniform(-share, share) * view.cols, dy = rng.uniform(-share, share) * view.rows;
  const double cx = 0.5 * (view.cols - 1), cy = 0.5 * (view.rows - 1);
  // out(p) = view(centre + (p - centre) / s + d): the box scaled by 1/s and shifted by d.
  const cv::Matx23d out_from_view(sx, 0, cx - sx * (cx + dx), 0, sy, cy - sy * (cy + dy));
  cv::Mat out;
  cv::warpAffine(view, out, out_from_view, view.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat RelitView(const cv::Mat& view) {
  static const cv::Mat lut = [] {
    cv::Mat t(1, 256, CV_8U);
    for (int v = 0; v < 256; ++v) t.at<uchar>(v) = cv::saturate_cast<uchar>(0.7 * 255.0 * std::pow(v / 255.0, 1.5));
    return t;
  }();
  cv::Mat out;
  cv::LUT(view, lut, out);
  return out;
}

RowMatrix LandmarkSfaEstimator::Features(const std::vector<cv::Mat>& views, int threads) const {
  return network_.Execute(NormalizedViews(views, {normalization_, local_contrast_sigma_}), threads);
}

RowMatrix LandmarkSfaEstimator::Predict(const std::vector<cv::Mat>& views, int threads) const {
  RowMatrix xy = regressor_.Predict(Features(views, threads));
  bounds_.Clamp(&xy);
  return xy;
}

RowMatrix LandmarkSfaEstimator::Predict(const std::vector<cv::Mat>& views, std::vector<Support>* support,
                                        const SupportThresholds& thresholds, int threads) const {
  const RowMatrix features = Features(views, threads);
  RowMatrix xy = regressor_.Predict(features);
  bounds_.Clamp(&xy);
  *support = support_.Evaluate(features, ViewThumbnails(views), thresholds);
  return xy;
}

void LandmarkSfaEstimator::Save(const std::filesystem::path& dir) const {
  ModelWriter w("landmark_sfa_estimator");
  w.meta()["landmark"] = landmark_;
  w.meta()["view_box_px"] = {view_w_, view_h_};
  w.meta()["network"] = network_.Write(w, "network.");
  regressor_.Write(w, &w.meta());
  w.meta()["area_m"] = {bounds_.min_x, bounds_.min_y, bounds_.max_x, bounds_.max_y};
  w.meta()["view_normalization"] = ViewNormalizationName(normalization_);
  if (normalization_ == ViewNormalization::kLocal) w.meta()["local_contrast_sigma"] = local_contrast_sigma_;
  if (!support_.empty()) w.meta()["support"] = support_.Write(w, "support.");
  if (geometry_)
    w.meta()["geometry"] = {{"position_m", {geometry_->position_in_world.x(), geometry_->position_in_world.y()}},
                            {"size_px_m", geometry_->size_px_m},
                            {"views", geometry_->views}};
  w.Save(dir);
}

LandmarkSfaEstimator LandmarkSfaEstimator::Load(const std::filesystem::path& dir) {
  const ModelReader r = ModelReader::Load(dir);
  r.RequireType("landmark_sfa_estimator");
  const auto box = r.Meta<std::vector<double>>(r.meta(), "view_box_px");
  if (box.size() != 2 || !(box[0] > 0) || !(box[1] > 0))
    throw Error((dir / "model.json").string() + ": field 'view_box_px': expected [width, height] > 0");
  LandmarkSfaEstimator est(r.Meta<int>(r.meta(), "landmark"), box[0], box[1],
                           sfa::HierarchicalNetwork::Read(r, r.Meta<nlohmann::json>(r.meta(), "network"), "network."),
                           PositionRegressor::Read(r, r.meta()));
  est.set_bounds(ReadArea(r));
  // `view_normalization` since 2026-12-25; before, `normalize_views` (true: global), and before
  // that neither (they never normalized).
  if (r.meta().contains("view_normalization")) {
    const ViewNormalization n = ParseViewNormalization(r.Meta<std::string>(r.meta(), "view_normalization"),
                                                       (dir / "model.json").string() + ": field 'view_normalization'");
    const double sigma = n == ViewNormalization::kLocal ? r.Meta<double>(r.meta(), "local_contrast_sigma") : 4;
    if (!(sigma >= 0.5 && sigma <= 30))
      throw Error((dir / "model.json").string() + ": field 'local_contrast_sigma': must be 0.5..30 px");
    est.set_view_normalization(n, sigma);
  } else if (r.meta().contains("normalize_views") && r.Meta<bool>(r.meta(), "normalize_views")) {
    est.set_view_normalization(ViewNormalization::kGlobal);
  }
  // Absent in models written before the support figures (their estimates all count as supported).
  if (r.meta().contains("support"))
    est.set_support(SupportModel::Read(r, r.Meta<nlohmann::json>(r.meta(), "support"), "support."));
  // Absent in models written before the geometry check, and where the views did not fix it.
  if (r.meta().contains("geometry")) {
    const nlohmann::json g = r.Meta<nlohmann::json>(r.meta(), "geometry");
    const auto p = r.Meta<std::vector<double>>(g, "position_m");
    LandmarkGeometry geo;
    geo.size_px_m = r.Meta<double>(g, "size_px_m");
    geo.views = r.Meta<long>(g, "views");
    if (p.size() != 2 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !(geo.size_px_m > 0) || geo.views < 1)
      throw Error((dir / "model.json").string() + ": field 'geometry': expected position_m [x, y], size_px_m > 0, views >= 1");
    geo.position_in_world = {p[0], p[1]};
    est.set_geometry(geo);
  }
  return est;
}

AreaBounds ReadArea(const ModelReader& r) {
  const auto a = r.Meta<std::vector<double>>(r.meta(), "area_m");
  if (a.size() != 4 || !(a[2] >= a[0]) || !(a[3] >= a[1]))
    throw Error((r.dir() / "model.json").string() + ": field 'area_m': expected [min_x, min_y, max_x, max_y]");
  return {a[0], a[1], a[2], a[3]};
}

namespace {

// One trained alternative: a network, its regressor and its validation report.
struct NetworkChoice {
  sfa::HierarchicalNetwork network;
  PositionRegressor regressor;
  EstimatorReport report;
  Normalization normalize;
  RowMatrix features;  // the network's output for every view of the stream
  Eigen::VectorXd held_out_errors;  // m, the regressor's error on each held-out view
};

void CheckEnoughViews(const ViewStream& stream, const LandmarkSfaOptions& options) {
  if (long(stream.views.size()) < options.min_views)
    throw Error("landmark " + std::to_string(stream.landmark) + " (" + stream.name + ") was detected in only " +
                std::to_string(stream.views.size()) + " frames of the mapping recording (at least " +
                std::to_string(options.min_views) + " are needed): check its detector or drop it from landmarks.json");
}

// The alternative top nodes: the network's top node with each of options.top_degrees.
std::vector<sfa::SfaNodeOptions> TopAlternatives(const sfa::HierarchyOptions& net, const LandmarkSfaOptions& options) {
  std::vector<sfa::SfaNodeOptions> tops;
  for (int degree : options.top_degrees) {
    tops.push_back(net.layers.back().node);
    tops.back().degree = degree;
  }
  if (tops.empty()) tops.push_back(net.layers.back().node);
  return tops;
}

// Trains the networks of every top alternative on the stream's views (after `normalize`) and keeps in *best the one with the lowest selection error so far. A network
// that cannot be trained (degenerate data, e.g. a layer's outputs of too low rank) is skipped
// with a note, its message kept in *first_error.
void ConsiderNetworks(const ViewStream& stream, const RowMatrix& targets, const std::vector<bool>& mask,
                      const LandmarkSfaOptions& options, const sfa::HierarchyOptions& net,
                      const Normalization& normalize, std::optional<NetworkChoice>* best, std::string* first_error) {
  const std::vector<cv::Mat> views = NormalizedViews(stream.views, normalize);
  std::vector<sfa::HierarchicalNetwork> networks;
  try {
    networks = sfa::TrainHierarchyTops(sfa::InMemoryViews(TrainingViewSequences(
                                           stream, views, mask,
                                           {options.light_jitter, options.occluder_jitter, options.crop_jitter,
                                            options.light_jitter_seed},
                                           normalize)),
                                       net,
                                       TopAlternatives(net, options));
  } catch (const Error& e) {
    if (first_error->empty()) *first_error = e.what();
    std::fprintf(stderr, "note: landmark %d: the network on views normalized '%s' could not be trained (%s); skipped\n",
                 stream.landmark, ViewNormalizationName(normalize.mode).c_str(), e.what());
    return;
  }
  for (sfa::HierarchicalNetwork& network : networks) {
    EstimatorReport r;
    RowMatrix features = network.Execute(views);
    Eigen::VectorXd held_out_errors;
    PositionRegressor reg = [&] {
      try {
        return FitAndValidate(features, targets, mask, options.regression, options.knn, &r, &held_out_errors);
      } catch (const Error& e) {
        throw Error("landmark " + std::to_string(stream.landmark) + " (" + stream.name + "): " + e.what());
      }
    }();
    r.relit_validation_median = RelitValidationMedian(network, reg, stream.views, targets, mask, normalize);
    if (*best && !(SelectionError(r, options.light_robust) < SelectionError((*best)->report, options.light_robust)))
      continue;
    r.top_degree = network.options().layers.back().node.degree;
    r.view_normalization = ViewNormalizationName(normalize.mode);
    *best = NetworkChoice{std::move(network), std::move(reg), r, normalize, std::move(features),
                          std::move(held_out_errors)};
  }
}

}  // namespace

LandmarkSfaEstimator TrainLandmarkSfa(const ViewStream& stream, const RowMatrix& targets,
                                      const std::vector<bool>& mask, const LandmarkSfaOptions& options,
                                      EstimatorReport* report) {
  options.Check();
  CheckEnoughViews(stream, options);
  sfa::HierarchyOptions net = options.network;
  net.input_width = net.input_height = stream.size;
  net.input_channels = stream.channels;
  // Every (view normalization, top layer) pair; the one with the lowest selection error is kept.
  std::optional<NetworkChoice> best;
  std::string first_error;
  for (ViewNormalization n : options.view_normalizations)
    ConsiderNetworks(stream, targets, mask, options, net, {n, options.local_contrast_sigma}, &best, &first_error);
  if (!best) throw Error("landmark " + std::to_string(stream.landmark) + " (" + stream.name + "): " + first_error);
  if (report) *report = best->report;
  LandmarkSfaEstimator est(stream.landmark, stream.view_w, stream.view_h, std::move(best->network),
                           std::move(best->regressor));
  est.set_view_normalization(best->normalize.mode, best->normalize.sigma);
  est.set_bounds(AreaBounds::Of(targets));
  SupportOptions so = options.support;
  so.num_features = int(std::min<long>(so.num_features, best->features.cols()));
  est.set_support(
      SupportModel::Fit(best->features, ViewThumbnails(stream.views), targets, mask, best->held_out_errors, so));
  return est;
}

}  // namespace slowmark
