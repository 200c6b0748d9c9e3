#include "poses/similarity.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/error.h"

namespace slowmark {

namespace {

template <int D>
using Points = Eigen::Matrix<double, D, Eigen::Dynamic>;

template <int D>
Similarity<D> UmeyamaT(const Points<D>& src, const Points<D>& dst, bool estimate_scale) {
  using Vector = Eigen::Matrix<double, D, 1>;
  using Matrix = Eigen::Matrix<double, D, D>;
  const Eigen::Index n = src.cols();
  if (n != dst.cols()) throw Error("Umeyama: point sets differ in size");
  if (n < 2) throw Error("Umeyama: needs at least 2 point pairs, got " + std::to_string(n));
  const Vector src_mean = src.rowwise().mean();
  const Vector dst_mean = dst.rowwise().mean();
  const Points<D> src_c = src.colwise() - src_mean;
  const Points<D> dst_c = dst.colwise() - dst_mean;
  const double src_var = src_c.squaredNorm() / n;
  if (src_var <= 1e-24) throw Error("Umeyama: the source points all coincide");
  const Matrix sigma = dst_c * src_c.transpose() / n;
  Eigen::JacobiSVD<Matrix> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vector s = Vector::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(D - 1) = -1;
  Similarity<D> t;
  t.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  t.scale = estimate_scale ? svd.singularValues().dot(s) / src_var : 1.0;
  t.translation = dst_mean - t.scale * (t.rotation * src_mean);
  return t;
}

template <int D>
std::vector<double> ResidualsT(const Similarity<D>& transform, const Points<D>& src,
                               const Points<D>& dst) {
  std::vector<double> r(src.cols());
  for (Eigen::Index i = 0; i < src.cols(); ++i)
    r[i] = (dst.col(i) - transform(src.col(i))).norm();
  return r;
}

// Selects the columns where mask is true.
template <int D>
Points<D> Select(const Points<D>& points, const std::vector<bool>& mask, int count) {
  Points<D> out(D, count);
  int j = 0;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (mask[i]) out.col(j++) = points.col(i);
  return out;
}

int CountInliers(const std::vector<double>& residuals, double threshold, std::vector<bool>* mask) {
  int count = 0;
  for (size_t i = 0; i < residuals.size(); ++i) {
    (*mask)[i] = residuals[i] <= threshold;
    count += (*mask)[i];
  }
  return count;
}

// Iterations needed so that a sample of `sample_size` all-inliers is drawn with `confidence`.
int NeededIterations(double inlier_ratio, int sample_size, double confidence, int cap) {
  const double p_good = std::pow(inlier_ratio, sample_size);
  if (p_good >= 1.0) return 1;
  if (p_good <= 0.0) return cap;
  const double k = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  return static_cast<int>(std::min<double>(cap, std::ceil(k)));
}

// D distinct random column indices.
template <int D>
std::array<int, D> Sample(int n, std::mt19937_64* rng) {
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::array<int, D> idx;
  for (int k = 0; k < D; ++k) {
    bool repeated = true;
    while (repeated) {
      idx[k] = pick(*rng);
      repeated = std::find(idx.begin(), idx.begin() + k, idx[k]) != idx.begin() + k;
    }
  }
  return idx;
}

// Refits on the inliers until the set stops growing; fills the RMS residual.
template <int D>
void Refine(const Points<D>& src, const Points<D>& dst, const RansacSimilarityOptions& options,
            RansacSimilarityResult<D>* best) {
  std::vector<bool> mask(src.cols());
  for (int round = 0; round < 3; ++round) {
    const Similarity<D> refit = UmeyamaT<D>(Select<D>(src, best->inliers, best->inlier_count),
                                            Select<D>(dst, best->inliers, best->inlier_count),
                                            options.estimate_scale);
    const int count = CountInliers(ResidualsT<D>(refit, src, dst), options.inlier_threshold, &mask);
    if (count < best->inlier_count) break;
    const bool same = mask == best->inliers;
    best->transform = refit;
    best->inliers = mask;
    best->inlier_count = count;
    if (same) break;
  }
  double sum = 0;
  const auto residuals = ResidualsT<D>(best->transform, src, dst);
  for (size_t i = 0; i < residuals.size(); ++i)
    if (best->inliers[i]) sum += residuals[i] * residuals[i];
  best->rms_inlier_residual = std::sqrt(sum / best->inlier_count);
}

template <int D>
RansacSimilarityResult<D> RansacT(const Points<D>& src, const Points<D>& dst,
                                  const RansacSimilarityOptions& options) {
  options.Check();
  const int n = static_cast<int>(src.cols());
  if (n != dst.cols()) throw Error("RansacSimilarity: point sets differ in size");
  if (n < std::max(options.min_inliers, D))
    throw Error("RansacSimilarity: " + std::to_string(n) + " point pairs, fewer than the " +
                std::to_string(std::max(options.min_inliers, D)) + " required");
  std::mt19937_64 rng(options.random_seed);
  RansacSimilarityResult<D> best;
  std::vector<bool> mask(n);
  int needed = options.max_iterations;
  int it = 0;
  for (; it < needed; ++it) {
    const std::array<int, D> idx = Sample<D>(n, &rng);
    Points<D> s(D, D), d(D, D);
    for (int k = 0; k < D; ++k) {
      s.col(k) = src.col(idx[k]);
      d.col(k) = dst.col(idx[k]);
    }
    Similarity<D> t;
    try {
      t = UmeyamaT<D>(s, d, options.estimate_scale);
    } catch (const Error&) {
      continue;  // a degenerate sample
    }
    if (!(t.scale > 0) || !std::isfinite(t.scale)) continue;
    const int count = CountInliers(ResidualsT<D>(t, src, dst), options.inlier_threshold, &mask);
    if (count > best.inlier_count) {
      best.inlier_count = count;
      best.inliers = mask;
      best.transform = t;
      needed = NeededIterations(static_cast<double>(count) / n, D, options.confidence,
                                options.max_iterations);
    }
  }
  best.iterations = it;
  if (best.inlier_count < options.min_inliers)
    throw Error("RansacSimilarity: the best of " + std::to_string(it) + " samples has " +
                std::to_string(best.inlier_count) + " inliers within " +
                std::to_string(options.inlier_threshold) + ", fewer than the " +
                std::to_string(options.min_inliers) + " required");
  Refine<D>(src, dst, options, &best);
  return best;
}

}  // namespace

Similarity2 Umeyama(const Eigen::Matrix2Xd& src, const Eigen::Matrix2Xd& dst,
                    bool estimate_scale) {
  return UmeyamaT<2>(src, dst, estimate_scale);
}
Similarity3 Umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                    bool estimate_scale) {
  return UmeyamaT<3>(src, dst, estimate_scale);
}

std::vector<double> AlignmentResiduals(const Similarity2& transform, const Eigen::Matrix2Xd& src,
                                       const Eigen::Matrix2Xd& dst) {
  return ResidualsT<2>(transform, src, dst);
}
std::vector<double> AlignmentResiduals(const Similarity3& transform, const Eigen::Matrix3Xd& src,
                                       const Eigen::Matrix3Xd& dst) {
  return ResidualsT<3>(transform, src, dst);
}

void RansacSimilarityOptions::Check() const {
  if (!(inlier_threshold > 0)) throw UsageError("ransac: inlier_threshold must be > 0");
  if (max_iterations < 1) throw UsageError("ransac: max_iterations must be >= 1");
  if (!(confidence > 0 && confidence < 1))
    throw UsageError("ransac: confidence must be in (0, 1)");
  if (min_inliers < 2) throw UsageError("ransac: min_inliers must be >= 2");
}

RansacSimilarityResult<2> RansacSimilarity(const Eigen::Matrix2Xd& src,
                                           const Eigen::Matrix2Xd& dst,
                                           const RansacSimilarityOptions& options) {
  return RansacT<2>(src, dst, options);
}
RansacSimilarityResult<3> RansacSimilarity(const Eigen::Matrix3Xd& src,
                                           const Eigen::Matrix3Xd& dst,
                                           const RansacSimilarityOptions& options) {
  return RansacT<3>(src, dst, options);
}

}  // namespace slowmark
