// Similarity alignment of two point sets: dst ≈ s R src + t (DESIGN.md §5, poses).
//
// Used to bring a COLMAP model (arbitrary frame and scale) onto odometry, tags or truth.
//   * Umeyama (1991), "Least-squares estimation of transformation parameters between two
//     point patterns": the closed-form least-squares similarity, through an SVD of the
//     cross-covariance, with the reflection fix.
//   * RANSAC around it: minimal samples of 3 points (2 in the plane), inliers within a
//     residual threshold (m, in the destination frame), refit on the best inlier set.
// Points are columns; src and dst have the same count. Units: whatever dst is in (m).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace slowmark {

struct Similarity3 {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const {
    return scale * (rotation * p) + translation;
  }
  // Applies to each column.
  Eigen::Matrix3Xd Apply(const Eigen::Matrix3Xd& points) const;
};

// Least-squares similarity taking src onto dst. With estimate_scale = false, scale is 1
// (a rigid fit). Needs at least 3 points that are not all collinear for a unique rotation;
// with collinear points the rotation about their line is the one of smallest angle that
// Umeyama's SVD gives. Throws Error when fewer than 2 points or all points coincide.
Similarity3 Umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                    bool estimate_scale = true);

// Per-column residual |dst_i - T(src_i)| (m).
std::vector<double> AlignmentResiduals(const Similarity3& transform, const Eigen::Matrix3Xd& src,
                                       const Eigen::Matrix3Xd& dst);

struct RansacSimilarityOptions {
  double inlier_threshold = 0.5;  // m, residual in dst units below which a pair is an inlier
  int max_iterations = 2000;
  double confidence = 0.999;      // stop once a better set is this unlikely to exist
  int min_inliers = 3;
  bool estimate_scale = true;
  uint64_t seed = 1;              // deterministic sampling
  void Check() const;             // throws UsageError
};

struct RansacSimilarityResult {
  Similarity3 transform;          // refit on all inliers
  std::vector<bool> inliers;      // per column
  int inlier_count = 0;
  int iterations = 0;
  double rms_inlier_residual = 0; // m
};

// RANSAC + Umeyama. Throws Error when no sample reaches options.min_inliers.
RansacSimilarityResult RansacSimilarity(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                                        const RansacSimilarityOptions& options = {});

}  // namespace slowmark
