#include "poses/similarity.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>

#include "core/error.h"

namespace slowmark {
namespace {

Similarity3 KnownSimilarity() {
  Similarity3 t;
  t.scale = 2.5;
  t.rotation = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation = Eigen::Vector3d(4, -2, 1.5);
  return t;
}

Eigen::Matrix3Xd RandomPoints(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5, 5);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

TEST(Similarity, UmeyamaRecoversAKnownSimilarityExactly) {
  const Similarity3 truth = KnownSimilarity();
  const Eigen::Matrix3Xd src = RandomPoints(20, 3);
  const Similarity3 fit = Umeyama(src, truth.Apply(src));
  EXPECT_NEAR(fit.scale, truth.scale, 1e-12);
  EXPECT_LT((fit.rotation - truth.rotation).norm(), 1e-12);
  EXPECT_LT((fit.translation - truth.translation).norm(), 1e-11);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
}

TEST(Similarity, UmeyamaNeverReturnsAReflection) {
  // A mirrored destination: the best proper rotation, not the mirror.
  const Eigen::Matrix3Xd src = RandomPoints(10, 5);
  Eigen::Matrix3Xd dst = src;
  dst.row(0) *= -1;
  const Similarity3 fit = Umeyama(src, dst);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
}

TEST(Similarity, RigidFitKeepsScaleOne) {
  Similarity3 truth = KnownSimilarity();
  truth.scale = 1.0;
  const Eigen::Matrix3Xd src = RandomPoints(8, 7);
  const Similarity3 fit = Umeyama(src, truth.Apply(src), /*estimate_scale=*/false);
  EXPECT_EQ(fit.scale, 1.0);
  EXPECT_LT((fit.translation - truth.translation).norm(), 1e-11);
}

TEST(Similarity, CoincidentPointsAreAnError) {
  Eigen::Matrix3Xd src(3, 4);
  src.colwise() = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(Umeyama(src, src), Error);
  const Eigen::Matrix3Xd one = src.leftCols(1);
  EXPECT_THROW(Umeyama(one, one), Error);
}

TEST(Similarity, RansacIgnoresOutliersThatBreakUmeyama) {
  const Similarity3 truth = KnownSimilarity();
  const int n = 60;
  const Eigen::Matrix3Xd src = RandomPoints(n, 11);
  Eigen::Matrix3Xd dst = truth.Apply(src);
  std::mt19937_64 rng(13);
  std::normal_distribution<double> noise(0, 0.01);
  for (int i = 0; i < n; ++i) dst.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  // 30 % gross outliers, metres away.
  for (int i = 0; i < n; i += 3) dst.col(i) += Eigen::Vector3d(8, -6, 5);
  const Similarity3 plain = Umeyama(src, dst);
  EXPECT_GT(std::abs(plain.scale - truth.scale) + (plain.translation - truth.translation).norm(),
            0.5);  // least squares alone is pulled away

  RansacSimilarityOptions options;
  options.inlier_threshold = 0.1;
  const RansacSimilarityResult<3> r = RansacSimilarity(src, dst, options);
  EXPECT_EQ(r.inlier_count, n - n / 3);
  for (int i = 0; i < n; ++i) EXPECT_EQ(r.inliers[i], i % 3 != 0) << i;
  EXPECT_NEAR(r.transform.scale, truth.scale, 0.01);
  EXPECT_LT((r.transform.translation - truth.translation).norm(), 0.05);
  EXPECT_LT(r.rms_inlier_residual, 0.04);
}

TEST(Similarity, RansacFailsClearlyWithoutEnoughInliers) {
  const Eigen::Matrix3Xd src = RandomPoints(10, 17);
  const Eigen::Matrix3Xd dst = RandomPoints(10, 19);
  RansacSimilarityOptions options;
  options.inlier_threshold = 1e-6;
  options.min_inliers = 8;
  EXPECT_THROW(RansacSimilarity(src, dst, options), Error);
  options.inlier_threshold = -1;
  EXPECT_THROW(RansacSimilarity(src, dst, options), UsageError);
}


TEST(Similarity, PlanarFitOfAStraightDriveIsUnique) {
  // Collinear points: in the plane two distinct points fix scale, angle and translation.
  Similarity2 truth;
  truth.scale = 0.37;
  truth.rotation = Eigen::Rotation2Dd(2.1).toRotationMatrix();
  truth.translation = Eigen::Vector2d(10, -4);
  Eigen::Matrix2Xd src(2, 12);
  for (int i = 0; i < 12; ++i) src.col(i) = Eigen::Vector2d(1.0 + 0.8 * i, -0.5 + 0.3 * i);
  const Similarity2 fit = Umeyama(src, truth.Apply(src));
  EXPECT_NEAR(fit.scale, truth.scale, 1e-12);
  EXPECT_LT((fit.rotation - truth.rotation).norm(), 1e-12);
  EXPECT_LT((fit.translation - truth.translation).norm(), 1e-11);

  Eigen::Matrix2Xd dst = truth.Apply(src);
  dst.col(4) += Eigen::Vector2d(3, 3);  // one outlier
  RansacSimilarityOptions options;
  options.inlier_threshold = 0.01;
  const RansacSimilarityResult<2> r = RansacSimilarity(src, dst, options);
  EXPECT_EQ(r.inlier_count, 11);
  EXPECT_FALSE(r.inliers[4]);
  EXPECT_NEAR(r.transform.scale, truth.scale, 1e-9);
}

}  // namespace
}  // namespace slowmark
