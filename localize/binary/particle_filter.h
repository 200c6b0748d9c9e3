// Particle filter over a binary map (ICRA 2010 §III-D, eqs. (7)–(9)).
//
// State: on a location-ID map (1D) a continuous location ID s in [0, places − 1]; on a cell map
// (2D) a pose (x, y, yaw) in the world frame (m, m, rad).
// Each viewpoint:
//   Motion (eq. (7)): odometry increment in the previous robot frame when available; else the
//     optical-flow motion bit (moving: a forward step of motion_bit_step with noise and a free
//     heading change; still: a small jitter). 1D: the travelled distance / id_spacing IDs.
//   Perception (eq. (8)): weights × c_L^(m/K') (eq. (4), m matching active bits with the place
//     under the particle); then, when the effective sample size 1 / Σ w² falls below
//     resample_ess_fraction · N, low-variance (systematic) resampling.
//   Sensor resetting (eq. (9); Lenser & Veloso 2000): reset_fraction of the particles (1 %),
//     chosen at random, are replaced by places retrieved from the code index with the current
//     code (Hamming ball of growing radius); new particles get the mean weight. 2D: uniform in
//     the retrieved cell with a random heading.
// Estimate: the weighted mode of particle positions on a grid of estimate_radius cells, refined
// by the weighted mean of the particles within estimate_radius of it; spread = their weighted
// RMS distance to that mean (m), mass = their share of the weight.
// The particle set, resampling and the mode estimate are localize/binary/pose_particles.h.
// Time: O(N) per viewpoint, no allocation after construction (see bench/binary_bench.cpp).
#pragma once

#include <optional>
#include <vector>

#include "core/geometry.h"
#include "localize/binary/binary_map.h"
#include "localize/binary/fast_random.h"
#include "localize/binary/pose_particles.h"

namespace slowmark::binary {

struct ParticleFilterOptions {
  int particles = 10000;              // N
  double c_l = 2.0;                   // c_L of eq. (4), > 1
  double resample_ess_fraction = 0.5; // resample when ESS < this · N
  double reset_fraction = 0.01;       // share of particles replaced from retrieval per viewpoint
  int reset_max_radius = 3;           // largest Hamming radius searched for reset hits
  double odometry_distance_noise = 0.2;  // fraction of the odometry step, standard deviation
  double odometry_min_noise = 0.03;   // m per viewpoint, standard deviation added to every step
  double odometry_yaw_noise = 0.05;   // rad per viewpoint, standard deviation
  double motion_bit_step = 0.07;      // m per viewpoint travelled when the motion bit says moving
  double motion_bit_step_noise = 0.5; // fraction of motion_bit_step, standard deviation
  double motion_bit_yaw_noise = 0.25; // rad per viewpoint while moving (heading unknown)
  double still_noise = 0.01;          // m per viewpoint when the robot is still
  double estimate_radius = 1.0;       // m, mode cell size and averaging radius of Estimate()
  uint64_t random_seed = 1;
  void Check() const;
};

// What moved since the previous viewpoint. Give odometry when it exists, else the motion bit.
struct MotionInput {
  std::optional<Pose2> odometry_delta;  // in the previous robot frame (m, m, rad)
  std::optional<bool> moving;           // optical-flow motion bit (OpticalFlowMotion)
};

struct PositionEstimate {
  double x = 0, y = 0;   // m, world frame
  double spread = 0;     // m, weighted RMS distance of the particles around (x, y)
  double mass = 0;       // share of the weight within estimate_radius, 0..1
  double location_id = -1;  // 1D maps: the weighted mean location ID of the mode, else −1
};

class ParticleFilter {
 public:
  // The map must outlive the filter.
  ParticleFilter(const BinaryMap& map, const ParticleFilterOptions& options);
  const ParticleFilterOptions& options() const { return options_; }
  // Particles uniformly over the map (1D: all IDs; 2D: known cells, random heading).
  void Reset();
  void Motion(const MotionInput& motion);        // eq. (7)
  void Perception(Code code);                    // eq. (8) + resampling
  void SensorReset(Code code);                   // eq. (9)
  // One viewpoint: Motion, Perception, SensorReset.
  void Step(const MotionInput& motion, Code code);
  PositionEstimate Estimate() const;
  double EffectiveSampleSize() const;
  int resample_count() const { return resample_count_; }

  // Particle state (for tests): s or x, y, yaw; normalized weights.
  const std::vector<double>& xs() const { return p_.x; }
  const std::vector<double>& ys() const { return p_.y; }
  const std::vector<double>& weights() const { return p_.w; }

 private:
  long PlaceOf(int i) const;
  void Resample();
  void PlaceParticle(int i, size_t place);

  const BinaryMap& map_;
  ParticleFilterOptions options_;
  FastRandom random_;
  bool one_d_;
  PoseParticles p_;
  std::vector<int> hits_;
  std::vector<double> likelihood_;      // c_L^(m/K') for m = 0..K'
  mutable std::vector<double> px_, py_; // 1D: the positions of the particles' location IDs
  mutable ModeFinder mode_;
  int resample_count_ = 0;
};

}  // namespace slowmark::binary
