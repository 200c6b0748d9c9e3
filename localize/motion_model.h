// Motion models of the temporal filter (localize/temporal_filter.h): they move every particle of
// a pose set (x, y in m, yaw in rad, world frame) by one frame's motion, with noise.
//
// Odometry (Thrun, Burgard & Fox, Probabilistic Robotics, §5.4, Table 5.6
// sample_motion_model_odometry, in the standard-deviation form of ROS AMCL's "diff" model):
// the increment (dx, dy, dyaw) of the wheel odometry in the previous robot frame is split into
// a first rotation rot1 = atan2(dy, dx), a translation trans = hypot(dx, dy) and a second
// rotation rot2 = dyaw − rot1 (rot1 = 0 below 1 cm, and measured from the nearer of forward and
// backward for the noise, as AMCL does). Each particle draws
//   rot1' = rot1 − N(0, α1·rot1² + α2·trans²)
//   trans' = trans − N(0, α3·trans² + α4·(rot1² + rot2²))
//   rot2' = rot2 − N(0, α1·rot2² + α2·trans²)
// (N(0, v): variance v) and moves by rot1', trans', rot2'. Units: α1 rad²/rad², α2 rad²/m²,
// α3 m²/m², α4 m²/rad². min_translation_noise / min_rotation_noise add a per-frame floor
// (beyond AMCL) so that a robot standing still keeps some spread.
//
// Constant velocity (no odometry): every particle moves by the filter's last estimated
// velocity (m per frame, world frame, at most max_speed, times `damping`) plus Gaussian noise of
// noise_floor + noise_fraction·|v| per axis, and its yaw by N(0, yaw_noise²).
#pragma once

#include "core/geometry.h"
#include "localize/binary/fast_random.h"
#include "localize/binary/pose_particles.h"

namespace slowmark {

struct OdometryMotionOptions {
  double alpha1 = 0.1;    // rad²/rad²: rotation variance per squared rotation
  double alpha2 = 0.05;   // rad²/m²: rotation variance per squared distance
  double alpha3 = 0.01;   // m²/m²: translation variance per squared distance
  double alpha4 = 0.005;  // m²/rad²: translation variance per squared rotation
  double min_translation_noise = 0.005;  // m per frame, standard deviation, on x and y
  double min_rotation_noise = 0.01;      // rad per frame, standard deviation
  void Check() const;
};

struct ConstantVelocityOptions {
  double damping = 0.8;         // share of the last estimated velocity kept, 0..1
  double noise_floor = 0.05;    // m per frame, standard deviation per axis
  double noise_fraction = 0.5;  // of |v|, standard deviation per axis
  double yaw_noise = 0.1;       // rad per frame, standard deviation
  double max_speed = 0.5;       // m per frame, longer velocities are shortened to this
  void Check() const;
};

// Moves every particle by the odometry increment `delta` (previous robot frame: m, m, rad).
void SampleOdometryMotion(const Pose2& delta, const OdometryMotionOptions& options, binary::FastRandom* random,
                          binary::PoseParticles* particles);

// Moves every particle by `velocity` (m per frame, world frame) under the constant-velocity model.
void SampleConstantVelocityMotion(const Eigen::Vector2d& velocity, const ConstantVelocityOptions& options,
                                  binary::FastRandom* random, binary::PoseParticles* particles);

}  // namespace slowmark
