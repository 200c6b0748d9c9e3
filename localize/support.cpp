#include "localize/support.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/options.h"
#include "localize/estimator.h"

namespace slowmark {

void SupportOptions::Check() const {
  CheckOption(num_features >= 1 && num_features <= sfa::kMaxSfaDim, "SupportOptions", "num_features",
              "must be 1..8192", num_features);
  CheckOption(k >= 1 && k <= 1000, "SupportOptions", "k", "must be 1..1000", k);
  CheckOption(reference_quantile > 0 && reference_quantile <= 1, "SupportOptions", "reference_quantile",
              "must be in (0, 1]", reference_quantile);
}

void SupportThresholds::Check() const {
  CheckOption(max_distance_ratio > 0, "SupportThresholds", "max_distance_ratio", "must be > 0", max_distance_ratio);
  CheckOption(max_appearance_ratio > 0, "SupportThresholds", "max_appearance_ratio", "must be > 0",
              max_appearance_ratio);
  CheckOption(max_spread_m > 0, "SupportThresholds", "max_spread_m", "must be > 0 m", max_spread_m);
}

sfa::RowMatrix ViewThumbnails(const std::vector<cv::Mat>& views) {
  constexpr int kSide = 12;
  sfa::RowMatrix out(long(views.size()), kSide * kSide);
  cv::parallel_for_(cv::Range(0, int(views.size())), [&](const cv::Range& r) {
    cv::Mat grey, small;
    for (int i = r.start; i < r.end; ++i) {
      const cv::Mat& v = views[size_t(i)];
      if (v.channels() == 3) cv::cvtColor(v, grey, cv::COLOR_BGR2GRAY);
      else grey = v;
      cv::resize(grey, small, cv::Size(kSide, kSide), 0, 0, cv::INTER_AREA);
      small.convertTo(small, CV_64F);
      cv::Scalar mean, stddev;
      cv::meanStdDev(small, mean, stddev);
      const double scale = stddev[0] > 1.0 ? 1.0 / stddev[0] : 0.0;  // flatter than 1 grey level: zeros
      for (int k = 0; k < kSide * kSide; ++k) out(i, k) = (small.at<double>(k) - mean[0]) * scale;
    }
  });
  return out;
}

namespace {

double Quantile(const Eigen::VectorXd& v, double q) {
  std::vector<double> sorted(v.data(), v.data() + v.size());
  std::sort(sorted.begin(), sorted.end());
  const size_t at = std::min(sorted.size() - 1, size_t(std::max(1.0, std::ceil(q * double(sorted.size())))) - 1);
  return std::max(sorted[at], 1e-9);
}

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Pool-adjacent-violators: the non-decreasing sequence nearest to `values` in weighted least
// squares.
std::vector<double> NonDecreasing(const std::vector<double>& values, const std::vector<double>& weights) {
  struct Block {
    double value, weight;
    size_t count;
  };
  std::vector<Block> blocks;
  for (size_t i = 0; i < values.size(); ++i) {
    blocks.push_back({values[i], weights[i], 1});
    while (blocks.size() > 1 && blocks[blocks.size() - 2].value > blocks.back().value) {
      const Block b = blocks.back();
      blocks.pop_back();
      Block& a = blocks.back();
      a.value = (a.value * a.weight + b.value * b.weight) / (a.weight + b.weight);
      a.weight += b.weight;
      a.count += b.count;
    }
  }
  std::vector<double> out;
  for (const Block& b : blocks) out.insert(out.end(), b.count, b.value);
  return out;
}

constexpr double kFlatRatio = 1e3;  // the ratio of a view without contrast: no support

// The ratio the expected error is calibrated on: the larger of the two, kFlatRatio when flat.
double RatioOf(double distance_ratio, double appearance_ratio, bool flat) {
  return flat ? kFlatRatio : std::max(distance_ratio, appearance_ratio);
}

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0; }

}  // namespace

ErrorCalibration ErrorCalibration::Fit(const Eigen::VectorXd& ratios, const Eigen::VectorXd& errors) {
  if (ratios.size() != errors.size() || ratios.size() == 0)
    throw Error("error calibration: " + std::to_string(ratios.size()) + " ratios and " +
                std::to_string(errors.size()) + " errors (need the same number, at least 1)");
  std::vector<std::pair<double, double>> sorted;
  for (long i = 0; i < ratios.size(); ++i) {
    if (!FiniteNonNegative(ratios(i)) || !FiniteNonNegative(errors(i)))
      throw Error("error calibration: ratio " + std::to_string(ratios(i)) + " or error " + std::to_string(errors(i)) +
                  " of held-out view " + std::to_string(i) + " is not a finite number >= 0");
    sorted.emplace_back(ratios(i), errors(i));
  }
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const size_t bins = std::clamp<size_t>(n / kMinPerBin, 1, kMaxBins);
  std::vector<double> r, e, w;
  for (size_t b = 0; b < bins; ++b) {
    const size_t lo = b * n / bins, hi = (b + 1) * n / bins;
    std::vector<double> br, be;
    for (size_t i = lo; i < hi; ++i) {
      br.push_back(sorted[i].first);
      be.push_back(sorted[i].second);
    }
    const double median_r = MedianOf(br);
    if (!r.empty() && !(median_r > r.back())) {  // tied ratios: pool with the previous bin
      e.back() = (e.back() * w.back() + MedianOf(be) * double(be.size())) / (w.back() + double(be.size()));
      w.back() += double(be.size());
      continue;
    }
    r.push_back(median_r);
    e.push_back(MedianOf(be));
    w.push_back(double(be.size()));
  }
  e = NonDecreasing(e, w);
  ErrorCalibration c;
  for (size_t i = 0; i < r.size(); ++i) c.knots_.emplace_back(r[i], e[i]);
  return c;
}

ErrorCalibration ErrorCalibration::FromKnots(std::vector<std::pair<double, double>> knots, const std::string& where) {
  if (knots.empty()) throw Error(where + ": no knots");
  for (size_t i = 0; i < knots.size(); ++i) {
    if (!FiniteNonNegative(knots[i].first) || !FiniteNonNegative(knots[i].second))
      throw Error(where + ": knot " + std::to_string(i) + " is not two finite numbers >= 0");
    if (i > 0 && !(knots[i].first > knots[i - 1].first))
      throw Error(where + ": knot " + std::to_string(i) + "'s ratio is not above the one before");
  }
  ErrorCalibration c;
  c.knots_ = std::move(knots);
  return c;
}

double ErrorCalibration::ExpectedError(double ratio) const {
  if (ratio <= knots_.front().first) return knots_.front().second;
  if (ratio >= knots_.back().first) return knots_.back().second;
  const auto hi = std::upper_bound(knots_.begin(), knots_.end(), ratio,
                                   [](double v, const std::pair<double, double>& k) { return v < k.first; });
  const auto lo = hi - 1;
  const double t = (ratio - lo->first) / (hi->first - lo->first);
  return lo->second + t * (hi->second - lo->second);
}

void SupportModel::Neighbours(const sfa::RowMatrix& ref, const sfa::RowMatrix& ref_pos,
                              const Eigen::Ref<const sfa::RowMatrix>& q_all, int k, Eigen::VectorXd* distance,
                              Eigen::VectorXd* spread) {
  const long n = ref.rows(), m = ref.cols(), kk = std::min<long>(k, n);
  distance->resize(q_all.rows());
  spread->resize(q_all.rows());
  const Eigen::VectorXd ref_sq = ref.rowwise().squaredNorm();
  constexpr long kChunk = 128;  // queries per blocked distance product
  const long chunks = (q_all.rows() + kChunk - 1) / kChunk;
  cv::parallel_for_(cv::Range(0, int(chunks)), [&](const cv::Range& range) {
    std::vector<std::pair<double, long>> d(static_cast<size_t>(n));
    for (long chunk = range.start; chunk < range.end; ++chunk) {
      const long r0 = chunk * kChunk, rows = std::min(kChunk, q_all.rows() - r0);
      const sfa::RowMatrix q = q_all.middleRows(r0, rows).leftCols(m);
      const sfa::RowMatrix cross = q * ref.transpose();  // ‖q − t‖² = ‖q‖² + ‖t‖² − 2 q·t
      for (long i = 0; i < rows; ++i) {
        const double q_sq = q.row(i).squaredNorm();
        for (long j = 0; j < n; ++j) d[size_t(j)] = {std::max(0.0, q_sq + ref_sq(j) - 2.0 * cross(i, j)), j};
        std::nth_element(d.begin(), d.begin() + (kk - 1), d.end());
        double sum = 0;
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (long c = 0; c < kk; ++c) {
          sum += std::sqrt(d[size_t(c)].first);
          mean += ref_pos.row(d[size_t(c)].second).transpose();
        }
        mean /= double(kk);
        double var = 0;
        for (long c = 0; c < kk; ++c) var += (ref_pos.row(d[size_t(c)].second).transpose() - mean).squaredNorm();
        (*distance)(r0 + i) = sum / double(kk);
        (*spread)(r0 + i) = std::sqrt(var / double(kk));
      }
    }
  });
}

SupportModel SupportModel::Fit(const sfa::RowMatrix& features, const sfa::RowMatrix& thumbnails,
                               const sfa::RowMatrix& positions, const std::vector<bool>& mask,
                               const Eigen::VectorXd& held_out_errors, const SupportOptions& o) {
  o.Check();
  if (features.rows() != positions.rows() || thumbnails.rows() != positions.rows() || positions.cols() != 2 ||
      size_t(features.rows()) != mask.size())
    throw Error("support model: " + std::to_string(features.rows()) + " feature rows, " +
                std::to_string(thumbnails.rows()) + " thumbnails, " + std::to_string(positions.rows()) +
                " positions and " + std::to_string(mask.size()) +
                " mask entries (need the same number, positions of 2 columns)");
  if (features.cols() < o.num_features)
    throw Error("support model: " + std::to_string(o.num_features) + " features asked for, " +
                std::to_string(features.cols()) + " given");
  const sfa::RowMatrix f = features.leftCols(o.num_features);
  const sfa::RowMatrix train = SelectRows(f, mask, false), held = SelectRows(f, mask, true);
  if (train.rows() == 0 || held.rows() == 0)
    throw Error("support model: needs both training and held-out views (" + std::to_string(train.rows()) + " and " +
                std::to_string(held.rows()) + ")");
  if (held_out_errors.size() != held.rows())
    throw Error("support model: " + std::to_string(held_out_errors.size()) + " held-out errors for " +
                std::to_string(held.rows()) + " held-out views");
  const sfa::RowMatrix train_pos = SelectRows(positions, mask, false);
  Eigen::VectorXd dist, spread, appearance;
  Neighbours(train, train_pos, held, o.k, &dist, &spread);
  SupportModel model;
  model.options_ = o;
  model.reference_distance_ = Quantile(dist, o.reference_quantile);
  const sfa::RowMatrix held_thumbnails = SelectRows(thumbnails, mask, true);
  Neighbours(SelectRows(thumbnails, mask, false), train_pos, held_thumbnails, o.k, &appearance, &spread);
  model.appearance_reference_ = Quantile(appearance, o.reference_quantile);
  Eigen::VectorXd ratios(held.rows());
  for (long i = 0; i < held.rows(); ++i)
    ratios(i) = RatioOf(dist(i) / model.reference_distance_, appearance(i) / model.appearance_reference_,
                        held_thumbnails.row(i).squaredNorm() == 0);
  model.calibration_ = ErrorCalibration::Fit(ratios, held_out_errors);
  model.features_ = f;
  model.thumbnails_ = thumbnails;
  model.positions_ = positions;
  return model;
}

std::vector<Support> SupportModel::Evaluate(const Eigen::Ref<const sfa::RowMatrix>& features,
                                            const Eigen::Ref<const sfa::RowMatrix>& thumbnails,
                                            const SupportThresholds& t) const {
  t.Check();
  std::vector<Support> out(size_t(features.rows()));
  if (empty() || features.rows() == 0) return out;
  if (features.cols() < features_.cols() || thumbnails.rows() != features.rows() || thumbnails.cols() != thumbnails_.cols())
    throw Error("support model: uses " + std::to_string(features_.cols()) + " features and thumbnails of " +
                std::to_string(thumbnails_.cols()) + ", given " + std::to_string(features.cols()) + " and " +
                std::to_string(thumbnails.rows()) + " x " + std::to_string(thumbnails.cols()));
  Eigen::VectorXd dist, spread, appearance, unused;
  Neighbours(features_, positions_, features, options_.k, &dist, &spread);
  Neighbours(thumbnails_, positions_, thumbnails, options_.k, &appearance, &unused);
  for (size_t i = 0; i < out.size(); ++i) {
    Support& s = out[i];
    s.distance_ratio = dist(long(i)) / reference_distance_;
    // A view without contrast (a thumbnail of zeros) is like no mapping view: no support.
    const bool flat = thumbnails.row(long(i)).squaredNorm() == 0;
    s.appearance_ratio = flat ? kFlatRatio : appearance(long(i)) / appearance_reference_;
    s.spread_m = spread(long(i));
    s.expected_error_m = calibration_.ExpectedError(RatioOf(s.distance_ratio, s.appearance_ratio, flat));
    s.low_confidence =
        s.distance_ratio > t.max_distance_ratio || s.appearance_ratio > t.max_appearance_ratio || s.spread_m > t.max_spread_m;
  }
  return out;
}

nlohmann::json SupportModel::Write(ModelWriter& w, const std::string& prefix) const {
  w.Put(prefix + "features", features_);
  w.Put(prefix + "positions", positions_);
  w.Put(prefix + "thumbnails", thumbnails_);
  return {{"num_features", features_.cols()}, {"samples", features_.rows()}, {"k", options_.k},
          {"thumbnail_size", thumbnails_.cols()},
          {"reference_quantile", options_.reference_quantile}, {"reference_distance", reference_distance_},
          {"appearance_reference_distance", appearance_reference_}, {"error_calibration", calibration_.knots()}};
}

SupportModel SupportModel::Read(const ModelReader& r, const nlohmann::json& meta, const std::string& prefix) {
  SupportModel m;
  const std::string where = (r.dir() / "model.json").string() + ": field 'support'";
  m.options_.num_features = r.Meta<int>(meta, "num_features");
  m.options_.k = r.Meta<int>(meta, "k");
  m.options_.reference_quantile = r.Meta<double>(meta, "reference_quantile");
  m.reference_distance_ = r.Meta<double>(meta, "reference_distance");
  m.appearance_reference_ = r.Meta<double>(meta, "appearance_reference_distance");
  const long thumb = r.Meta<long>(meta, "thumbnail_size");
  const long n = r.Meta<long>(meta, "samples");
  try {
    m.options_.Check();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (n < 1 || thumb < 1 || !(m.reference_distance_ > 0) || !std::isfinite(m.reference_distance_) ||
      !(m.appearance_reference_ > 0) || !std::isfinite(m.appearance_reference_))
    throw Error(where + ": samples and thumbnail_size must be >= 1 and the reference distances finite numbers > 0");
  if (!meta.contains("error_calibration"))
    throw Error(where + ": field 'error_calibration': missing (the model was mapped by an older slowmark, "
                "before the expected errors: run `slowmark map` again)");
  const nlohmann::json knots = r.Meta<nlohmann::json>(meta, "error_calibration");
  std::vector<std::pair<double, double>> parsed;
  if (!knots.is_array()) throw Error(where + ": field 'error_calibration': expected [[ratio, m], ...]");
  for (const nlohmann::json& k : knots) {
    if (!k.is_array() || k.size() != 2 || !k[0].is_number() || !k[1].is_number())
      throw Error(where + ": field 'error_calibration': expected [[ratio, m], ...]");
    parsed.emplace_back(k[0].get<double>(), k[1].get<double>());
  }
  m.calibration_ = ErrorCalibration::FromKnots(std::move(parsed), where + ": field 'error_calibration'");
  m.features_ = r.Get(prefix + "features", n, m.options_.num_features);
  m.positions_ = r.Get(prefix + "positions", n, 2);
  m.thumbnails_ = r.Get(prefix + "thumbnails", n, thumb);
  return m;
}

}  // namespace slowmark
