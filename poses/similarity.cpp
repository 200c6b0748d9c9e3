#include "poses/similarity.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/error.h"

namespace slowmark {

Eigen::Matrix3Xd Similarity3::Apply(const Eigen::Matrix3Xd& points) const {
  return (scale * (rotation * points)).colwise() + translation;
}

Similarity3 Umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                    bool estimate_scale) {
  const Eigen::Index n = src.cols();
  if (n != dst.cols()) throw Error("Umeyama: point sets differ in size");
  if (n < 2) throw Error("Umeyama: needs at least 2 point pairs, got " + std::to_string(n));
  const Eigen::Vector3d src_mean = src.rowwise().mean();
  const Eigen::Vector3d dst_mean = dst.rowwise().mean();
  const Eigen::Matrix3Xd src_c = src.colwise() - src_mean;
  const Eigen::Matrix3Xd dst_c = dst.colwise() - dst_mean;
  const double src_var = src_c.squaredNorm() / n;
  if (src_var <= 1e-24) throw Error("Umeyama: the source points all coincide");
  const Eigen::Matrix3d sigma = dst_c * src_c.transpose() / n;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2) = -1;
  Similarity3 t;
  t.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  t.scale = estimate_scale ? svd.singularValues().dot(s) / src_var : 1.0;
  t.translation = dst_mean - t.scale * (t.rotation * src_mean);
  return t;
}

std::vector<double> AlignmentResiduals(const Similarity3& transform, const Eigen::Matrix3Xd& src,
                                       const Eigen::Matrix3Xd& dst) {
  std::vector<double> r(src.cols());
  for (Eigen::Index i = 0; i < src.cols(); ++i) r[i] = (dst.col(i) - transform(src.col(i))).norm();
  return r;
}

void RansacSimilarityOptions::Check() const {
  if (!(inlier_threshold > 0)) throw UsageError("ransac: inlier_threshold must be > 0");
  if (max_iterations < 1) throw UsageError("ransac: max_iterations must be >= 1");
  if (!(confidence > 0 && confidence < 1)) throw UsageError("ransac: confidence must be in (0, 1)");
  if (min_inliers < 2) throw UsageError("ransac: min_inliers must be >= 2");
}

namespace {

// Selects the columns where mask is true.
Eigen::Matrix3Xd Select(const Eigen::Matrix3Xd& points, const std::vector<bool>& mask, int count) {
  Eigen::Matrix3Xd out(3, count);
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

}  // namespace

RansacSimilarityResult RansacSimilarity(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                                        const RansacSimilarityOptions& options) {
  options.Check();
  const int n = static_cast<int>(src.cols());
  if (n != dst.cols()) throw Error("RansacSimilarity: point sets differ in size");
  if (n < options.min_inliers)
    throw Error("RansacSimilarity: " + std::to_string(n) + " point pairs, fewer than the " +
                std::to_string(options.min_inliers) + " inliers required");
  constexpr int kSample = 3;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  RansacSimilarityResult best;
  std::vector<bool> mask(n);
  int needed = options.max_iterations;
  int it = 0;
  for (; it < needed && it < options.max_iterations; ++it) {
    int idx[kSample];
    idx[0] = pick(rng);
    do idx[1] = pick(rng); while (n > 1 && idx[1] == idx[0]);
    do idx[2] = pick(rng); while (n > 2 && (idx[2] == idx[0] || idx[2] == idx[1]));
    Eigen::Matrix3Xd s(3, kSample), d(3, kSample);
    for (int k = 0; k < kSample; ++k) { s.col(k) = src.col(idx[k]); d.col(k) = dst.col(idx[k]); }
    Similarity3 t;
    try { t = Umeyama(s, d, options.estimate_scale); } catch (const Error&) { continue; }
    if (!(t.scale > 0) || !std::isfinite(t.scale)) continue;
    const int count = CountInliers(AlignmentResiduals(t, src, dst), options.inlier_threshold, &mask);
    if (count > best.inlier_count) {
      best.inlier_count = count;
      best.inliers = mask;
      best.transform = t;
      needed = NeededIterations(static_cast<double>(count) / n, kSample, options.confidence,
                                options.max_iterations);
    }
  }
  best.iterations = it;
  if (best.inlier_count < options.min_inliers)
    throw Error("RansacSimilarity: the best of " + std::to_string(it) + " samples has " +
                std::to_string(best.inlier_count) + " inliers within " +
                std::to_string(options.inlier_threshold) + ", fewer than the " +
                std::to_string(options.min_inliers) + " required");
  // Refit on the inliers, then take the inliers of the refit (twice converges in practice).
  for (int round = 0; round < 2; ++round) {
    const Similarity3 refit = Umeyama(Select(src, best.inliers, best.inlier_count),
                                      Select(dst, best.inliers, best.inlier_count),
                                      options.estimate_scale);
    const int count =
        CountInliers(AlignmentResiduals(refit, src, dst), options.inlier_threshold, &mask);
    if (count < best.inlier_count) break;
    best.transform = refit;
    best.inliers = mask;
    best.inlier_count = count;
  }
  double sum = 0;
  const auto residuals = AlignmentResiduals(best.transform, src, dst);
  for (int i = 0; i < n; ++i)
    if (best.inliers[i]) sum += residuals[i] * residuals[i];
  best.rms_inlier_residual = std::sqrt(sum / best.inlier_count);
  return best;
}

}  // namespace slowmark
