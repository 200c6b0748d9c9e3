// The temporal filter (docs/design.md §5 localize; issue 26): one particle filter over the
// robot's pose (x, y, yaw) in the world that fuses, frame by frame, the wheel odometry, the
// per-landmark SFA estimates (ICIAP §3.3), the Fourier-SFA estimate and the binary-code
// likelihood (ICRA 2010 eq. (4)). It is online: the estimate of frame k depends on frames ≤ k
// only. Estimator name "filtered" (localize/estimates.h).
//
// Each frame (Step):
//   1. Motion: the odometry increment since the previous frame (absolute odometry poses in,
//      the increment is taken in the previous odometry frame) through the odometry model of
//      Probabilistic Robotics Table 5.6 / ROS AMCL (localize/motion_model.h); a frame without
//      odometry uses the constant-velocity model on the last two estimates.
//   2. Measurements: every position measurement's robust likelihood (Gaussian with σ from the
//      validation error plus a uniform floor, localize/position_measurement.h) and, with a
//      binary map, the code likelihood c_L^(m/K') of the cell under each particle (eq. (4);
//      unknown and off-map cells count as m = 0). Weights multiply; the set is resampled
//      (low-variance) when the effective sample size falls below resample_ess_fraction · N.
//   3. Sensor resetting (augmented MCL, Probabilistic Robotics Table 8.3, with Lenser & Veloso's
//      sensor resetting as in the binary prior's filter): the frame's fit is the mean over its
//      measurements of Σ w_i p(z | x_i) / p_peak(z) (0..1, independent of how many landmarks
//      were seen); short- and long-term averages w_fast, w_slow follow it. When the agreeing
//      supported measurements (AgreeingMeasurements over those not low-confidence, at least
//      reset_min_agreeing of them) all fit the particles worse than reset_max_fit — the filter
//      disagrees with them — in reset_min_frames frames in a row, a share
//      min(reset_max_fraction, 1 − w_fast / w_slow) of the particles, chosen at random, is
//      replaced by poses drawn around their consensus (its σ), with the mean weight; a share
//      reset_keep_heading_share of them keeps the filter's heading (with noise), the rest get a
//      uniform one (a kidnap may also turn the robot).
//      This is how it comes back after a kidnap. Low-confidence estimates still weigh (with
//      their larger σ) but never reset: the landmark estimates of views unlike the mapping
//      views are often wrong together for a stretch, and a reset onto them is what led the
//      filter astray. One frame of disagreement is not enough for the same reason.
//      (A consensus that moves by more than agree_radius + the odometry's distance between two
//      disagreeing frames starts the count again: a kidnapped robot's measurements stay together.)
//   4. Estimate: the weighted mode block of the positions (localize/binary/pose_particles.h,
//      cells of estimate_radius), its weighted mean, covariance and mean yaw (the weighted mean
//      of the headings' differences to their circular mean over a subsample).
// The filter starts on the first frame with a measurement: particles drawn around the
// measurements (σ each, uniform yaw); Initialize() starts it from a known pose instead. Before
// that Step returns nothing. The frame the filter starts on gets no motion update.
// Cost: O(N · (1 + measurements)) per frame; no allocation after construction (bench/localize_filter_bench.cpp).
// Deterministic for options.random_seed.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/geometry.h"
#include "localize/binary/binary_code.h"
#include "localize/binary/fast_random.h"
#include "localize/binary/pose_particles.h"
#include "localize/motion_model.h"
#include "localize/position_measurement.h"

namespace slowmark {
namespace binary {
class BinaryMap;
}

struct TemporalFilterOptions {
  int particles = 1000;                 // N (1..1e6)
  OdometryMotionOptions odometry;       // motion model with odometry
  ConstantVelocityOptions constant_velocity;  // motion model without odometry
  PositionLikelihoodOptions likelihood; // robust measurement likelihood and σ rules
  double binary_c_l = 2.0;              // c_L of ICRA 2010 eq. (4) for the code likelihood, > 1
  double resample_ess_fraction = 0.5;   // resample when ESS < this · N, 0..1
  double reset_alpha_slow = 0.001;      // long-term fit average rate, 0 < slow < fast <= 1
  double reset_alpha_fast = 0.1;        // short-term fit average rate
  double reset_max_fraction = 0.25;     // largest share of particles replaced in one frame, 0..1
  double reset_max_fit = 0.01;          // the filter disagrees when the agreeing measurements fit below this, 0..1
  int reset_min_agreeing = 1;           // measurements that must agree before particles are injected (>= 1)
  int reset_min_frames = 3;             // frames in a row of disagreement before particles are injected (>= 1)
  // Share of the injected particles that keep the filter's heading (+ N(0, reset_heading_noise²))
  // instead of a uniform one: a spurious reset then does not lose the heading, 0..1.
  double reset_keep_heading_share = 0.5;
  double reset_heading_noise = 0.2;     // rad
  double agree_radius = 1.5;            // m, measurements this close agree
  double estimate_radius = 0.5;         // m, cell size of the mode block
  double max_confident_sigma = 1.0;     // m, a larger spread marks the estimate low-confidence
  uint64_t random_seed = 1;
  void Check() const;
};

// What one frame brings. Reuse one object across frames (clear the vector) to avoid allocation.
struct FilterFrame {
  std::optional<Pose2> odometry;                  // absolute odometry pose (frames.csv odom_*), m, m, rad
  std::vector<PositionMeasurement> measurements;  // world frame
  std::optional<binary::Code> code;               // the frame's binary code (used with a binary map)
};

struct FilteredPose {
  Pose2 robot_in_world;                                  // m, m, rad
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // m², of (x, y) over the mode block
  double sigma = 0;        // m, RMS distance of the mode block's particles to (x, y) = sqrt(trace)
  double mass = 0;         // share of the weight in the mode block, 0..1
  bool low_confidence = false;  // sigma > max_confident_sigma
  int injected = 0;        // particles replaced by sensor resetting in this frame
};

class TemporalFilter {
 public:
  // `map` (optional) gives the code likelihood and must outlive the filter.
  explicit TemporalFilter(const TemporalFilterOptions& options, const binary::BinaryMap* map = nullptr);
  const TemporalFilterOptions& options() const { return options_; }
  // Starts from a known pose: particles N(robot_in_world, sigma_xy² per axis, sigma_yaw²).
  void Initialize(const Pose2& robot_in_world, double sigma_xy, double sigma_yaw);
  bool initialized() const { return initialized_; }
  // One frame, in order. Nothing until the filter has started (see the header comment).
  std::optional<FilteredPose> Step(const FilterFrame& frame);
  const binary::PoseParticles& particles() const { return particles_; }

 private:
  void Move(const FilterFrame& frame);
  void InitializeFromMeasurements(const std::vector<PositionMeasurement>& measurements);
  void Weigh(const FilterFrame& frame);
  void SensorReset(const std::vector<PositionMeasurement>& measurements);
  FilteredPose Estimate();
  double ModeHeading() const;  // rad, weighted mean heading of the mode block's particles

  TemporalFilterOptions options_;
  const binary::BinaryMap* map_;
  binary::FastRandom random_;
  binary::PoseParticles particles_;
  binary::ModeFinder mode_;
  std::vector<double> fit_;          // per measurement: Σ w_i p(z | x_i) / p_peak
  std::vector<PositionLikelihood> likelihoods_;
  std::vector<PositionMeasurement> supported_;  // this frame's supported measurements
  std::vector<double> supported_fit_;           // and their fit
  std::vector<double> code_likelihood_;  // c_L^(m/K') for m = 0..K'
  std::optional<Pose2> last_odometry_;
  std::optional<Eigen::Vector2d> last_position_, velocity_;  // m, m per frame (world)
  double w_slow_ = 0, w_fast_ = 0;
  double heading_ = 0;  // rad, the last estimate's heading
  int injected_ = 0;
  int disagreeing_frames_ = 0;                 // frames in a row the filter disagreed with the consensus
  Eigen::Vector2d last_consensus_ = Eigen::Vector2d::Zero();  // m, of the last disagreeing frame
  double driven_since_consensus_ = 0;          // m, odometry distance since that frame
  bool initialized_ = false;
  bool fresh_ = false;  // initialized on this frame: no motion before the first measurement
};

}  // namespace slowmark
