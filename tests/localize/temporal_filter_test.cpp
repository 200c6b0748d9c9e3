#include "localize/temporal_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "localize/filtered_estimates.h"

namespace slowmark {
namespace {

// The weighted mean and per-axis standard deviation of the particles.
struct Moments {
  double x = 0, y = 0, sd_x = 0, sd_y = 0;
};
Moments MomentsOf(const binary::PoseParticles& p) {
  Moments m;
  for (size_t i = 0; i < p.size(); ++i) {
    m.x += p.w[i] * p.x[i];
    m.y += p.w[i] * p.y[i];
  }
  for (size_t i = 0; i < p.size(); ++i) {
    m.sd_x += p.w[i] * (p.x[i] - m.x) * (p.x[i] - m.x);
    m.sd_y += p.w[i] * (p.y[i] - m.y) * (p.y[i] - m.y);
  }
  m.sd_x = std::sqrt(m.sd_x);
  m.sd_y = std::sqrt(m.sd_y);
  return m;
}

// Odometry that follows the truth exactly: the truth pose itself is the odometry pose.
FilterFrame Frame(const Pose2& odometry, std::vector<PositionMeasurement> measurements = {}) {
  FilterFrame f;
  f.odometry = odometry;
  f.measurements = std::move(measurements);
  return f;
}

double Distance(const FilteredPose& e, double x, double y) {
  return std::hypot(e.robot_in_world.x - x, e.robot_in_world.y - y);
}

TEST(TemporalFilter, DefaultsPassCheck) {
  EXPECT_NO_THROW(TemporalFilterOptions{}.Check());
  TemporalFilterOptions o;
  o.reset_alpha_slow = 0.5;  // not below reset_alpha_fast
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.odometry.alpha3 = -1;
  EXPECT_THROW(o.Check(), UsageError);
}

// A straight drive of 0.1 m per frame with exact odometry and no measurement: the mean stays on
// the truth and, with only α3 (translation noise per distance) on, the along-track standard
// deviation after k frames is sqrt(k · α3) · 0.1 m while the cross-track one stays 0.
TEST(TemporalFilter, StraightDriveKeepsTheMeanOnTruthAndSpreadGrowsAsTheModelSays) {
  TemporalFilterOptions o;
  o.particles = 20000;
  o.odometry = {};
  o.odometry.alpha1 = o.odometry.alpha2 = o.odometry.alpha4 = 0;
  o.odometry.alpha3 = 0.01;
  o.odometry.min_translation_noise = o.odometry.min_rotation_noise = 0;
  o.estimate_radius = 5;  // the whole cloud is the mode block
  TemporalFilter filter(o);
  filter.Initialize({0, 0, 0}, 0, 0);
  const double step = 0.1;
  for (int k = 0; k <= 50; ++k) {
    const std::optional<FilteredPose> e = filter.Step(Frame({step * k, 0, 0}));
    ASSERT_TRUE(e);
    const double predicted = std::sqrt(k * o.odometry.alpha3) * step;
    const Moments m = MomentsOf(filter.particles());
    EXPECT_NEAR(m.x, step * k, 0.005) << "frame " << k;
    EXPECT_NEAR(m.y, 0, 1e-9) << "frame " << k;
    EXPECT_NEAR(m.sd_x, predicted, 0.05 * predicted + 1e-9) << "frame " << k;
    EXPECT_NEAR(m.sd_y, 0, 1e-9) << "frame " << k;
    EXPECT_NEAR(e->sigma, predicted, 0.05 * predicted + 1e-9) << "frame " << k;
    EXPECT_NEAR(e->robot_in_world.x, step * k, 0.005);
    EXPECT_NEAR(e->robot_in_world.yaw, 0, 1e-9);
  }
}

// A Gaussian prior N((0, 0), 0.5²) times one measurement at (1, 0) with σ = 0.5: the product
// is centred at (0.5, 0) with σ = 0.5 / sqrt(2) per axis, so sqrt(trace) = 0.5 m.
TEST(TemporalFilter, OneLandmarkPullsLikeTheGaussianProduct) {
  TemporalFilterOptions o;
  o.particles = 50000;
  o.likelihood.outlier_share = 0.001;  // the floor is negligible within a few σ
  o.estimate_radius = 5;
  TemporalFilter filter(o);
  filter.Initialize({0, 0, 0}, 0.5, 0.1);
  const std::optional<FilteredPose> e = filter.Step(Frame({0, 0, 0}, {{Eigen::Vector2d(1, 0), 0.5}}));
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->robot_in_world.x, 0.5, 0.02);
  EXPECT_NEAR(e->robot_in_world.y, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(e->covariance(0, 0)), 0.5 / std::sqrt(2.0), 0.02);
  EXPECT_NEAR(std::sqrt(e->covariance(1, 1)), 0.5 / std::sqrt(2.0), 0.02);
  EXPECT_NEAR(e->sigma, 0.5, 0.03);
}

// A converged filter meets one estimate 10 m away: the uniform floor makes it almost equally
// likely everywhere near the robot, so the estimate moves by less than 0.1 m.
// Without the floor (a pure Gaussian) the same outlier drags it towards itself: the check that
// the floor is what does the work.
double OutlierShift(double outlier_share) {
  TemporalFilterOptions o;
  o.likelihood.outlier_share = outlier_share;
  TemporalFilter filter(o);
  filter.Initialize({2, 3, 0}, 0.3, 0.1);
  std::optional<FilteredPose> before;
  for (int k = 0; k < 10; ++k) before = filter.Step(Frame({0, 0, 0}, {{Eigen::Vector2d(2, 3), 0.3}}));
  EXPECT_LT(Distance(*before, 2, 3), 0.1);
  const std::optional<FilteredPose> after = filter.Step(Frame({0, 0, 0}, {{Eigen::Vector2d(12, 3), 0.3}}));
  return Distance(*after, before->robot_in_world.x, before->robot_in_world.y);
}

TEST(TemporalFilter, AnOutlierTenMetresAwayMovesTheEstimateLessThanTenCentimetres) {
  EXPECT_LT(OutlierShift(TemporalFilterOptions().likelihood.outlier_share), 0.1);
  EXPECT_GT(OutlierShift(0.0), 0.1);
}

// The truth of a slow arc at 0.1 m per frame; at frame 60 the robot is carried 5 m away and
// turned by 2 rad while the odometry goes on as if nothing happened. One landmark estimate per
// frame with σ = 0.3 m noise. The filter must come back within 0.5 m of the truth within 30
// frames of the jump and stay there.
TEST(TemporalFilter, RecoversFromAKidnap) {
  for (uint64_t seed : {1, 2, 3}) {
    TemporalFilterOptions o;
    o.random_seed = seed;
    TemporalFilter filter(o);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0, 0.3);
    Pose2 truth{1, 1, 0}, odometry{0, 0, 0};
    const int jump = 60, frames = 120;
    int back = -1;
    for (int k = 0; k < frames; ++k) {
      if (k > 0) {  // one step of the arc, in the robot frame
        const double ds = 0.1, dyaw = 0.02;
        for (Pose2* p : {&truth, &odometry}) {
          p->x += ds * std::cos(p->yaw);
          p->y += ds * std::sin(p->yaw);
          p->yaw = WrapAngle(p->yaw + dyaw);
        }
      }
      if (k == jump) truth = {truth.x + 4, truth.y + 3, WrapAngle(truth.yaw + 2)};
      const Eigen::Vector2d z(truth.x + noise(rng), truth.y + noise(rng));
      const std::optional<FilteredPose> e = filter.Step(Frame(odometry, {{z, 0.3}}));
      ASSERT_TRUE(e);
      const double error = Distance(*e, truth.x, truth.y);
      if (k >= 30 && k < jump) {
        EXPECT_LT(error, 0.5) << "seed " << seed << " frame " << k << " (before the jump)";
      }
      if (k >= jump && back < 0 && error < 0.5) back = k;
      if (back >= 0 && k >= back + 10) {
        EXPECT_LT(error, 0.5) << "seed " << seed << " frame " << k << " (after recovery)";
      }
    }
    ASSERT_GE(back, jump) << "seed " << seed << ": never back within 0.5 m";
    EXPECT_LE(back - jump, 30) << "seed " << seed;
  }
}

// The filter holds still at (0, 0) on exact odometry; from frame 40 a measurement 6 m away
// arrives every frame. Returns the first frame at which particles were injected, -1 if none.
int FirstInjection(const TemporalFilterOptions& o, bool supported, int frames_away) {
  TemporalFilter filter(o);
  filter.Initialize({0, 0, 0}, 0.1, 0.05);
  for (int k = 0; k < 40 + frames_away; ++k) {
    std::vector<PositionMeasurement> z;
    if (k < 40) z.push_back({Eigen::Vector2d(0, 0), 0.3, true});
    else z.push_back({Eigen::Vector2d(6, 0), 0.3, supported});
    const std::optional<FilteredPose> e = filter.Step(Frame({0, 0, 0}, z));
    if (e && e->injected > 0) return k;
  }
  return -1;
}

// Sensor resetting needs reset_min_frames frames in a row of disagreement, and supported
// measurements: low-confidence estimates never reset.
TEST(TemporalFilter, ResetsOnlyAfterSustainedSupportedDisagreement) {
  TemporalFilterOptions o;
  o.reset_min_frames = 3;
  EXPECT_EQ(FirstInjection(o, true, 2), -1);  // two frames away: not yet
  EXPECT_EQ(FirstInjection(o, true, 10), 42);  // the third
  o.reset_min_frames = 1;
  EXPECT_EQ(FirstInjection(o, true, 10), 40);
  EXPECT_EQ(FirstInjection(o, false, 30), -1);
  o.reset_min_frames = 0;
  EXPECT_THROW(o.Check(), UsageError);
}

// A consensus that jumps about between disagreeing frames (farther than agree_radius plus the
// distance driven) starts the count again.
TEST(TemporalFilter, AWanderingConsensusDoesNotReset) {
  TemporalFilterOptions o;
  TemporalFilter filter(o);
  filter.Initialize({0, 0, 0}, 0.1, 0.05);
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector2d z = k % 2 ? Eigen::Vector2d(6, 0) : Eigen::Vector2d(0, 6);
    const std::optional<FilteredPose> e = filter.Step(Frame({0, 0, 0}, {{z, 0.3, true}}));
    ASSERT_TRUE(e);
    EXPECT_EQ(e->injected, 0) << "frame " << k;
  }
}

// A recording of `frames` frames on a line with one landmark row per frame.
void MakeRun(int frames, Recording* rec, std::vector<Estimate>* rows) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.3);
  for (int k = 0; k < frames; ++k) {
    FrameRecord f;
    f.frame = k;
    f.t = 0.2 * k;
    f.truth = Pose2{0.1 * k, 0, 0};
    f.odom = Pose2{0.1 * k, 0, 0};
    rec->frames.push_back(f);
    rows->push_back({k, "landmark/0", 0.1 * k + noise(rng), noise(rng), 1 / 0.35});
    rows->push_back({k, "fused", 0.0, 0.0, 1});  // not a measurement: must not matter
  }
}

// Online: the filtered row of frame k does not change when frames after k are appended.
TEST(TemporalFilter, EstimateAtFrameKIgnoresLaterFrames) {
  Recording short_run, long_run;
  std::vector<Estimate> short_rows, long_rows;
  MakeRun(40, &short_run, &short_rows);
  MakeRun(80, &long_run, &long_rows);
  const std::vector<Estimate> a = FilterEstimates(short_run, short_rows, {});
  const std::vector<Estimate> b = FilterEstimates(long_run, long_rows, {});
  ASSERT_EQ(a.size(), 40u);
  ASSERT_EQ(b.size(), 80u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].frame, b[k].frame);
    EXPECT_EQ(a[k].estimator, "filtered");
    EXPECT_EQ(a[k].x, b[k].x) << "frame " << k;
    EXPECT_EQ(a[k].y, b[k].y) << "frame " << k;
    EXPECT_EQ(*a[k].yaw, *b[k].yaw) << "frame " << k;
    EXPECT_EQ(*a[k].sigma, *b[k].sigma) << "frame " << k;
  }
}

// Two landmarks of the same validation median straddle the truth's line 1 m either side. The one
// whose views are like the mapping views (expected error 0.2 m) pulls the estimate to itself;
// the other (1 m) hardly counts. Without the expected errors the two weigh alike.
double FilteredOffsetBetween(bool sigma_from_expected_error) {
  Recording run;
  std::vector<Estimate> rows;
  for (int k = 0; k < 40; ++k) {
    FrameRecord f;
    f.frame = k;
    f.t = 0.2 * k;
    f.truth = f.odom = Pose2{0.1 * k, 0, 0};
    run.frames.push_back(f);
    Estimate near(k, "landmark/0", 0.1 * k, 1.0, 1 / 0.5), far(k, "landmark/1", 0.1 * k, -1.0, 1 / 0.5);
    near.expected_error_m = 0.2;
    far.expected_error_m = 1.0;
    rows.push_back(near);
    rows.push_back(far);
  }
  TemporalFilterOptions o;
  o.likelihood.sigma_from_expected_error = sigma_from_expected_error;
  return FilterEstimates(run, rows, o).back().y;
}

TEST(TemporalFilter, AnEstimatesExpectedErrorSetsItsSigma) {
  // The Gaussian product of σ 0.2 / 1.177 and 1 / 1.177 m puts y at (25 - 1) / (25 + 1) = 0.92 m.
  EXPECT_NEAR(FilteredOffsetBetween(true), 0.92, 0.15);
  EXPECT_NEAR(FilteredOffsetBetween(false), 0.0, 0.15);
}

// A fixed seed gives the same estimates; another seed other ones.
TEST(TemporalFilter, FixedSeedGivesTheSameEstimates) {
  Recording run;
  std::vector<Estimate> rows;
  MakeRun(60, &run, &rows);
  TemporalFilterOptions o;
  const std::vector<Estimate> a = FilterEstimates(run, rows, o), b = FilterEstimates(run, rows, o);
  o.random_seed = 2;
  const std::vector<Estimate> c = FilterEstimates(run, rows, o);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  bool differs = false;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].x, b[k].x);
    EXPECT_EQ(a[k].y, b[k].y);
    EXPECT_EQ(*a[k].sigma, *b[k].sigma);
    differs = differs || a[k].x != c[k].x;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace slowmark
