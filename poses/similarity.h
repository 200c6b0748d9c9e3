// Similarity alignment of two point sets: dst ≈ s R src + t (docs/design.md §5, poses).
//
// Used to bring a COLMAP model (arbitrary frame and scale) onto odometry, tags or truth.
//   * Umeyama (1991), "Least-squares estimation of transformation parameters between two
//     point patterns": the closed-form least-squares similarity, through an SVD of the
//     cross-covariance, with the reflection fix.
//   * RANSAC around it: minimal samples of D points (2 in the plane, 3 in space), inliers within a
//     residual threshold (m, in the destination frame), refit on the best inlier set.
// Points are columns; src and dst have the same count. Units: whatever dst is in (m).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace slowmark {

// dst = scale * rotation * src + translation, in D = 2 (the ground plane) or 3 dimensions.
template <int D>
struct Similarity {
  using Vector = Eigen::Matrix<double, D, 1>;
  using Matrix = Eigen::Matrix<double, D, D>;
  using Points = Eigen::Matrix<double, D, Eigen::Dynamic>;
  double scale = 1.0;
  Matrix rotation = Matrix::Identity();
  Vector translation = Vector::Zero();

  Vector operator()(const Vector& p) const { return scale * (rotation * p) + translation; }
  // Applies to each column.
  Points Apply(const Points& points) const {
    return (scale * (rotation * points)).colwise() + translation;
  }
};
using Similarity2 = Similarity<2>;
using Similarity3 = Similarity<3>;

// Least-squares similarity taking src onto dst. With estimate_scale = false, scale is 1
// (a rigid fit). The rotation is always proper (determinant +1). In 3D, points on one line
// leave the rotation about that line undetermined (the SVD picks one); in 2D, two distinct
// points determine it. Throws Error when fewer than 2 points or all source points coincide.
Similarity2 Umeyama(const Eigen::Matrix2Xd& src, const Eigen::Matrix2Xd& dst,
                    bool estimate_scale = true);
Similarity3 Umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                    bool estimate_scale = true);

// Per-column residual |dst_i - T(src_i)| (dst units).
std::vector<double> AlignmentResiduals(const Similarity2& transform, const Eigen::Matrix2Xd& src,
                                       const Eigen::Matrix2Xd& dst);
std::vector<double> AlignmentResiduals(const Similarity3& transform, const Eigen::Matrix3Xd& src,
                                       const Eigen::Matrix3Xd& dst);

struct RansacSimilarityOptions {
  double inlier_threshold = 0.5;  // m, residual in dst units below which a pair is an inlier
  int max_iterations = 2000;
  double confidence = 0.999;      // stop once a better set is this unlikely to exist
  int min_inliers = 3;
  bool estimate_scale = true;
  uint64_t random_seed = 1;       // deterministic sampling
  void Check() const;             // throws UsageError
};

template <int D>
struct RansacSimilarityResult {
  Similarity<D> transform;        // refit on all inliers
  std::vector<bool> inliers;      // per column
  int inlier_count = 0;
  int iterations = 0;
  double rms_inlier_residual = 0; // dst units
};

// RANSAC + Umeyama: minimal samples of D points (2 in the plane, 3 in space). Throws Error
// when no sample reaches options.min_inliers.
RansacSimilarityResult<2> RansacSimilarity(const Eigen::Matrix2Xd& src,
                                           const Eigen::Matrix2Xd& dst,
                                           const RansacSimilarityOptions& options = {});
RansacSimilarityResult<3> RansacSimilarity(const Eigen::Matrix3Xd& src,
                                           const Eigen::Matrix3Xd& dst,
                                           const RansacSimilarityOptions& options = {});

}  // namespace slowmark
