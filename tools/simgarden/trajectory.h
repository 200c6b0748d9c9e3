// Robot trajectories over a scene, and wheel odometry with realistic drift.
//
//   random   a mower's random bouncing traversal: straight at 0.35 m/s, at an obstacle or the
//            boundary it stops, turns in place by a random angle (60 deg/s) until free
//   border   follows the lawn boundary 0.4 m inside it, counter-clockwise, lap after lap
//   infield  moves freely inside the boundary on smoothly curving paths
//   grid     a regular grid of free positions at 0.5 m spacing, each with a random heading
//            (sim18: 1190 positions; the ICIAP paper's test grid had about 1250)
//   stripes  mows parallel lanes 0.5 m apart, turning at the lane ends
// Times advance by 1 / frame_rate per frame.
#pragma once

#include <string>
#include <vector>

#include "core/geometry.h"
#include "tools/simgarden/scene.h"

namespace slowmark::sim {

struct TrajectoryOptions {
  std::string kind = "random";  // random | border | infield | grid | stripes
  int frames = 0;               // 0 = the kind's default (grid: all positions; others: 1500); <= 1000000
  double frame_rate = 5.0;      // Hz, finite, in (0, 1000]
  double speed = 0.35;          // m/s, in (0, 100]
  double turn_rate = 1.05;      // rad/s when turning in place, in (0, 100]
  double grid_spacing = 0.5;    // m, in [0.01, 100]
  double robot_radius = 0.3;    // m, clearance from obstacles and the boundary, 0..10
  uint64_t random_seed = 1;
  void Check() const;
};

const std::vector<std::string>& TrajectoryNames();

// Truth poses, one per frame.
std::vector<Pose2> MakeTrajectory(const Scene& scene, const TrajectoryOptions& options);

struct OdometryOptions {
  double scale_error = 0.015;     // systematic distance error (fraction), sign from the seed
  double distance_noise = 0.01;   // m / sqrt(m) random distance error
  double yaw_noise = 0.004;       // rad per step random heading error
  double yaw_drift = 0.004;       // rad per metre travelled, systematic (wheel slip)
  uint64_t random_seed = 1;
  void Check() const;
};

// Integrates noisy wheel odometry from the truth increments, starting at the first pose.
std::vector<Pose2> MakeOdometry(const std::vector<Pose2>& truth, const OdometryOptions& options);

}  // namespace slowmark::sim
