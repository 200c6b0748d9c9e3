#include "localize/binary/particle_filter.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {

void ParticleFilterOptions::Check() const {
  const char* o = "ParticleFilterOptions";
  CheckOption(particles >= 1 && particles <= 10'000'000, o, "particles", "must be in 1..1e7",
              particles);
  CheckOption(c_l > 1 && std::isfinite(c_l), o, "c_l", "must be > 1", c_l);
  CheckOption(resample_ess_fraction >= 0 && resample_ess_fraction <= 1, o,
              "resample_ess_fraction", "must be in [0, 1]", resample_ess_fraction);
  CheckOption(reset_fraction >= 0 && reset_fraction <= 1, o, "reset_fraction",
              "must be in [0, 1]", reset_fraction);
  CheckOption(reset_max_radius >= 0 && reset_max_radius <= 3, o, "reset_max_radius",
              "must be in 0..3", reset_max_radius);
  CheckOption(odometry_distance_noise >= 0, o, "odometry_distance_noise", "must be >= 0",
              odometry_distance_noise);
  CheckOption(odometry_min_noise >= 0, o, "odometry_min_noise", "must be >= 0", odometry_min_noise);
  CheckOption(odometry_yaw_noise >= 0, o, "odometry_yaw_noise", "must be >= 0", odometry_yaw_noise);
  CheckOption(motion_bit_step >= 0, o, "motion_bit_step", "must be >= 0", motion_bit_step);
  CheckOption(motion_bit_step_noise >= 0, o, "motion_bit_step_noise", "must be >= 0",
              motion_bit_step_noise);
  CheckOption(motion_bit_yaw_noise >= 0, o, "motion_bit_yaw_noise", "must be >= 0",
              motion_bit_yaw_noise);
  CheckOption(still_noise >= 0, o, "still_noise", "must be >= 0", still_noise);
  CheckOption(estimate_radius > 0, o, "estimate_radius", "must be > 0", estimate_radius);
}

ParticleFilter::ParticleFilter(const BinaryMap& map, const ParticleFilterOptions& options)
    : map_(map), options_(options), random_(options.random_seed),
      one_d_(map.kind() == BinaryMap::Kind::kLocations) {
  options_.Check();
  if (map_.known_places().empty()) throw Error("ParticleFilter: the map has no known place");
  const size_t n = size_t(options_.particles);
  p_.Resize(n);
  if (one_d_) {
    px_.resize(n);
    py_.resize(n);
  }
  likelihood_ = LikelihoodTable(options_.c_l, map_.active_bits());
  Reset();
}

void ParticleFilter::PlaceParticle(int i, size_t place) {
  if (one_d_) {
    p_.x[size_t(i)] = std::clamp(double(place) + random_.Uniform() - 0.5, 0.0,
                               double(map_.places() - 1));
    return;
  }
  const double s = map_.options().cell_size;
  const Eigen::Vector2d& c = map_.position(place);
  p_.x[size_t(i)] = c.x() + (random_.Uniform() - 0.5) * s;
  p_.y[size_t(i)] = c.y() + (random_.Uniform() - 0.5) * s;
  p_.yaw[size_t(i)] = (random_.Uniform() * 2 - 1) * kPi;
}

void ParticleFilter::Reset() {
  const auto& known = map_.known_places();
  for (int i = 0; i < options_.particles; ++i)
    PlaceParticle(i, known[random_.Below(uint32_t(known.size()))]);
  p_.SetUniformWeights();
}

long ParticleFilter::PlaceOf(int i) const {
  if (one_d_) return std::clamp(std::lround(p_.x[size_t(i)]), 0L, long(map_.places()) - 1);
  return map_.CellAt(p_.x[size_t(i)], p_.y[size_t(i)]);
}

void ParticleFilter::Motion(const MotionInput& motion) {
  const int n = options_.particles;
  const ParticleFilterOptions& o = options_;
  if (one_d_) {
    const double spacing = map_.id_spacing(), last = double(map_.places() - 1);
    double mean = 0, sd = 0;
    if (motion.odometry_delta) {
      const double d = std::copysign(std::hypot(motion.odometry_delta->x, motion.odometry_delta->y),
                                     motion.odometry_delta->x);
      mean = d / spacing;
      sd = (std::abs(d) * o.odometry_distance_noise + o.odometry_min_noise) / spacing;
    } else if (motion.moving.value_or(true)) {
      mean = o.motion_bit_step / spacing;
      sd = o.motion_bit_step * o.motion_bit_step_noise / spacing;
    } else {
      sd = o.still_noise / spacing;
    }
    for (int i = 0; i < n; ++i)
      p_.x[size_t(i)] = std::clamp(p_.x[size_t(i)] + mean + sd * random_.Normal(), 0.0, last);
    return;
  }
  if (motion.odometry_delta) {
    const Pose2& d = *motion.odometry_delta;
    const double step = std::hypot(d.x, d.y);
    const double sd = step * o.odometry_distance_noise + o.odometry_min_noise;
    for (int i = 0; i < n; ++i) {
      const double dx = d.x + sd * random_.Normal(), dy = d.y + sd * random_.Normal();
      const double yaw = p_.yaw[size_t(i)], c = std::cos(yaw), s = std::sin(yaw);
      p_.x[size_t(i)] += c * dx - s * dy;
      p_.y[size_t(i)] += s * dx + c * dy;
      p_.yaw[size_t(i)] = yaw + d.yaw + o.odometry_yaw_noise * random_.Normal();
    }
  } else if (motion.moving.value_or(true)) {
    for (int i = 0; i < n; ++i) {
      const double yaw = p_.yaw[size_t(i)] + o.motion_bit_yaw_noise * random_.Normal();
      const double step = o.motion_bit_step * (1 + o.motion_bit_step_noise * random_.Normal());
      p_.x[size_t(i)] += std::cos(yaw) * step;
      p_.y[size_t(i)] += std::sin(yaw) * step;
      p_.yaw[size_t(i)] = yaw;
    }
  } else {
    for (int i = 0; i < n; ++i) {
      p_.x[size_t(i)] += o.still_noise * random_.Normal();
      p_.y[size_t(i)] += o.still_noise * random_.Normal();
    }
  }
}

void ParticleFilter::Perception(Code code) {
  const Code mask = map_.active_mask();
  const int active = map_.active_bits();
  const std::vector<Code>& codes = map_.codes();
  double total = 0;
  for (int i = 0; i < options_.particles; ++i) {
    const long p = PlaceOf(i);
    double& w = p_.w[size_t(i)];
    if (p < 0) {
      w = 0;
    } else if (!map_.known(size_t(p))) {
      w *= likelihood_[0];
    } else {
      w *= likelihood_[size_t(active - __builtin_popcountll((code ^ codes[size_t(p)]) & mask))];
    }
    total += w;
  }
  if (!(total > 0)) {  // every particle left the map: start again
    Reset();
    return;
  }
  const double inv = 1.0 / total;
  for (double& w : p_.w) w *= inv;
  if (EffectiveSampleSize() < options_.resample_ess_fraction * options_.particles) Resample();
}

void ParticleFilter::Resample() {
  p_.Resample(random_.Uniform());
  ++resample_count_;
}

void ParticleFilter::SensorReset(Code code) {
  const int count = int(std::lround(options_.reset_fraction * options_.particles));
  if (count == 0) return;
  hits_.clear();
  map_.Retrieve(code, options_.reset_max_radius, 1, &hits_);
  if (hits_.empty()) return;
  const double mean_w = 1.0 / options_.particles;
  double total = 1.0;
  for (int k = 0; k < count; ++k) {
    const int i = int(random_.Below(uint32_t(options_.particles)));
    PlaceParticle(i, size_t(hits_[random_.Below(uint32_t(hits_.size()))]));
    total += mean_w - p_.w[size_t(i)];
    p_.w[size_t(i)] = mean_w;
  }
  const double inv = 1.0 / total;
  for (double& w : p_.w) w *= inv;
}

void ParticleFilter::Step(const MotionInput& motion, Code code) {
  Motion(motion);
  Perception(code);
  SensorReset(code);
}

double ParticleFilter::EffectiveSampleSize() const { return p_.EffectiveSampleSize(); }

PositionEstimate ParticleFilter::Estimate() const {
  const size_t n = size_t(options_.particles);
  const double* px = p_.x.data();
  const double* py = p_.y.data();
  if (one_d_) {  // the positions of the particles' location IDs
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& p = map_.position(size_t(PlaceOf(int(i))));
      px_[i] = p.x();
      py_[i] = p.y();
    }
    px = px_.data();
    py = py_.data();
  }
  const ModeCluster c = mode_.Find(px, py, p_.w.data(), n, options_.estimate_radius);
  PositionEstimate e;
  if (!(c.mass > 0)) return e;
  e.x = c.x;
  e.y = c.y;
  e.mass = c.mass;
  e.spread = c.spread;
  if (one_d_) {
    double ss = 0;
    for (size_t i = 0; i < n; ++i)
      if (mode_.Contains(px[i], py[i])) ss += p_.w[i] * p_.x[i];
    e.location_id = ss / c.mass;
  }
  return e;
}

}  // namespace slowmark::binary
