#include "localize/motion_model.h"

#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace slowmark {

void OdometryMotionOptions::Check() const {
  const char* o = "OdometryMotionOptions";
  CheckOption(alpha1 >= 0, o, "alpha1", "must be >= 0 rad²/rad²", alpha1);
  CheckOption(alpha2 >= 0, o, "alpha2", "must be >= 0 rad²/m²", alpha2);
  CheckOption(alpha3 >= 0, o, "alpha3", "must be >= 0 m²/m²", alpha3);
  CheckOption(alpha4 >= 0, o, "alpha4", "must be >= 0 m²/rad²", alpha4);
  CheckOption(min_translation_noise >= 0, o, "min_translation_noise", "must be >= 0 m", min_translation_noise);
  CheckOption(min_rotation_noise >= 0, o, "min_rotation_noise", "must be >= 0 rad", min_rotation_noise);
}

void ConstantVelocityOptions::Check() const {
  const char* o = "ConstantVelocityOptions";
  CheckOption(damping >= 0 && damping <= 1, o, "damping", "must be in [0, 1]", damping);
  CheckOption(noise_floor >= 0, o, "noise_floor", "must be >= 0 m", noise_floor);
  CheckOption(noise_fraction >= 0, o, "noise_fraction", "must be >= 0", noise_fraction);
  CheckOption(yaw_noise >= 0, o, "yaw_noise", "must be >= 0 rad", yaw_noise);
  CheckOption(max_speed >= 0, o, "max_speed", "must be >= 0 m per frame", max_speed);
}

namespace {
// WrapAngle for angles that left (-π, π] by a few turns at most, without fmod (the hot loops).
double WrapNear(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

// The smaller angle between a rotation and forward or backward motion (AMCL's rot noise term).
double RotationNoiseAngle(double rot) {
  return std::min(std::abs(WrapAngle(rot)), std::abs(WrapAngle(rot - kPi)));
}
}  // namespace

void SampleOdometryMotion(const Pose2& delta, const OdometryMotionOptions& o, binary::FastRandom* random,
                          binary::PoseParticles* p) {
  const double trans = std::hypot(delta.x, delta.y);
  const double rot1 = trans < 0.01 ? 0.0 : std::atan2(delta.y, delta.x);
  const double rot2 = WrapAngle(delta.yaw - rot1);
  const double n1 = RotationNoiseAngle(rot1), n2 = RotationNoiseAngle(rot2);
  const double sd_rot1 = std::sqrt(o.alpha1 * n1 * n1 + o.alpha2 * trans * trans);
  const double sd_trans = std::sqrt(o.alpha3 * trans * trans + o.alpha4 * (n1 * n1 + n2 * n2));
  const double sd_rot2 = std::sqrt(o.alpha1 * n2 * n2 + o.alpha2 * trans * trans);
  const double floor_xy = o.min_translation_noise, floor_yaw = o.min_rotation_noise;
  for (size_t i = 0; i < p->size(); ++i) {
    const double r1 = rot1 - sd_rot1 * random->Normal();
    const double t = trans - sd_trans * random->Normal();
    const double r2 = rot2 - sd_rot2 * random->Normal();
    const double heading = p->yaw[i] + r1;
    double x = p->x[i] + t * std::cos(heading), y = p->y[i] + t * std::sin(heading), yaw = heading + r2;
    if (floor_xy > 0) {
      x += floor_xy * random->Normal();
      y += floor_xy * random->Normal();
    }
    if (floor_yaw > 0) yaw += floor_yaw * random->Normal();
    p->x[i] = x;
    p->y[i] = y;
    p->yaw[i] = WrapNear(yaw);
  }
}

void SampleConstantVelocityMotion(const Eigen::Vector2d& velocity, const ConstantVelocityOptions& o,
                                  binary::FastRandom* random, binary::PoseParticles* p) {
  const double speed = velocity.norm();
  const Eigen::Vector2d v = o.damping * (speed > o.max_speed ? velocity * (o.max_speed / speed) : velocity);
  const double sd = o.noise_floor + o.noise_fraction * v.norm();
  for (size_t i = 0; i < p->size(); ++i) {
    p->x[i] += v.x() + sd * random->Normal();
    p->y[i] += v.y() + sd * random->Normal();
    p->yaw[i] = WrapNear(p->yaw[i] + o.yaw_noise * random->Normal());
  }
}

}  // namespace slowmark
