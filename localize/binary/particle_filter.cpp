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

double EffectiveSampleSize(const std::vector<double>& w) {
  double sum = 0, sum2 = 0;
  for (double v : w) {
    sum += v;
    sum2 += v * v;
  }
  return sum2 > 0 ? sum * sum / sum2 : 0.0;
}

void LowVarianceResample(const std::vector<double>& w, double u, std::vector<int>* chosen) {
  const size_t n = w.size();
  chosen->resize(n);
  double total = 0;
  for (double v : w) total += v;
  SLOWMARK_CHECK(total > 0 && n > 0) << "resampling needs positive weights";
  const double step = total / double(n);
  double r = u * step, c = w[0];
  size_t i = 0;
  for (size_t m = 0; m < n; ++m) {
    const double target = r + double(m) * step;
    while (c < target && i + 1 < n) c += w[++i];
    (*chosen)[m] = int(i);
  }
}

ParticleFilter::ParticleFilter(const BinaryMap& map, const ParticleFilterOptions& options)
    : map_(map), options_(options), random_(options.random_seed),
      one_d_(map.kind() == BinaryMap::Kind::kLocations) {
  options_.Check();
  if (map_.known_places().empty()) throw Error("ParticleFilter: the map has no known place");
  const size_t n = size_t(options_.particles);
  x_.resize(n);
  y_.resize(n);
  yaw_.resize(n);
  w_.resize(n);
  nx_.resize(n);
  ny_.resize(n);
  nyaw_.resize(n);
  chosen_.reserve(n);
  likelihood_ = LikelihoodTable(options_.c_l, map_.active_bits());
  Reset();
}

void ParticleFilter::PlaceParticle(int i, size_t place) {
  if (one_d_) {
    x_[size_t(i)] = std::clamp(double(place) + random_.Uniform() - 0.5, 0.0,
                               double(map_.places() - 1));
    return;
  }
  const double s = map_.options().cell_size;
  const Eigen::Vector2d& c = map_.position(place);
  x_[size_t(i)] = c.x() + (random_.Uniform() - 0.5) * s;
  y_[size_t(i)] = c.y() + (random_.Uniform() - 0.5) * s;
  yaw_[size_t(i)] = (random_.Uniform() * 2 - 1) * kPi;
}

void ParticleFilter::Reset() {
  const auto& known = map_.known_places();
  for (int i = 0; i < options_.particles; ++i)
    PlaceParticle(i, known[random_.Below(uint32_t(known.size()))]);
  std::fill(w_.begin(), w_.end(), 1.0 / options_.particles);
}

long ParticleFilter::PlaceOf(int i) const {
  if (one_d_) return std::clamp(std::lround(x_[size_t(i)]), 0L, long(map_.places()) - 1);
  return map_.CellAt(x_[size_t(i)], y_[size_t(i)]);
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
      x_[size_t(i)] = std::clamp(x_[size_t(i)] + mean + sd * random_.Normal(), 0.0, last);
    return;
  }
  if (motion.odometry_delta) {
    const Pose2& d = *motion.odometry_delta;
    const double step = std::hypot(d.x, d.y);
    const double sd = step * o.odometry_distance_noise + o.odometry_min_noise;
    for (int i = 0; i < n; ++i) {
      const double dx = d.x + sd * random_.Normal(), dy = d.y + sd * random_.Normal();
      const double yaw = yaw_[size_t(i)], c = std::cos(yaw), s = std::sin(yaw);
      x_[size_t(i)] += c * dx - s * dy;
      y_[size_t(i)] += s * dx + c * dy;
      yaw_[size_t(i)] = yaw + d.yaw + o.odometry_yaw_noise * random_.Normal();
    }
  } else if (motion.moving.value_or(true)) {
    for (int i = 0; i < n; ++i) {
      const double yaw = yaw_[size_t(i)] + o.motion_bit_yaw_noise * random_.Normal();
      const double step = o.motion_bit_step * (1 + o.motion_bit_step_noise * random_.Normal());
      x_[size_t(i)] += std::cos(yaw) * step;
      y_[size_t(i)] += std::sin(yaw) * step;
      yaw_[size_t(i)] = yaw;
    }
  } else {
    for (int i = 0; i < n; ++i) {
      x_[size_t(i)] += o.still_noise * random_.Normal();
      y_[size_t(i)] += o.still_noise * random_.Normal();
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
    double& w = w_[size_t(i)];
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
  for (double& w : w_) w *= inv;
  if (EffectiveSampleSize() < options_.resample_ess_fraction * options_.particles) Resample();
}

void ParticleFilter::Resample() {
  LowVarianceResample(w_, random_.Uniform(), &chosen_);
  for (int m = 0; m < options_.particles; ++m) {
    const size_t i = size_t(chosen_[size_t(m)]);
    nx_[size_t(m)] = x_[i];
    ny_[size_t(m)] = y_[i];
    nyaw_[size_t(m)] = yaw_[i];
  }
  x_.swap(nx_);
  y_.swap(ny_);
  yaw_.swap(nyaw_);
  std::fill(w_.begin(), w_.end(), 1.0 / options_.particles);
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
    total += mean_w - w_[size_t(i)];
    w_[size_t(i)] = mean_w;
  }
  const double inv = 1.0 / total;
  for (double& w : w_) w *= inv;
}

void ParticleFilter::Step(const MotionInput& motion, Code code) {
  Motion(motion);
  Perception(code);
  SensorReset(code);
}

double ParticleFilter::EffectiveSampleSize() const { return binary::EffectiveSampleSize(w_); }

PositionEstimate ParticleFilter::Estimate() const {
  // Positions of the particles (1D: of their location ID).
  const int n = options_.particles;
  const double r = options_.estimate_radius;
  auto position = [&](int i, double* px, double* py) {
    if (one_d_) {
      const Eigen::Vector2d& p = map_.position(size_t(PlaceOf(i)));
      *px = p.x();
      *py = p.y();
    } else {
      *px = x_[size_t(i)];
      *py = y_[size_t(i)];
    }
  };
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (int i = 0; i < n; ++i) {
    double px, py;
    position(i, &px, &py);
    min_x = std::min(min_x, px);
    min_y = std::min(min_y, py);
    max_x = std::max(max_x, px);
    max_y = std::max(max_y, py);
  }
  const long cols = long((max_x - min_x) / r) + 1, rows = long((max_y - min_y) / r) + 1;
  mode_bins_.assign(size_t(std::min(cols * rows, 4'000'000L)), 0.0);
  const bool binned = cols * rows <= 4'000'000L;
  auto bin_of = [&](double px, double py, long* bx, long* by) {
    *bx = std::min(cols - 1, long((px - min_x) / r));
    *by = std::min(rows - 1, long((py - min_y) / r));
  };
  long best_x = 0, best_y = 0;
  if (binned) {
    for (int i = 0; i < n; ++i) {
      double px, py;
      long bx, by;
      position(i, &px, &py);
      bin_of(px, py, &bx, &by);
      mode_bins_[size_t(by * cols + bx)] += w_[size_t(i)];
    }
    // The mode of the 3 × 3 box sums.
    double best = -1;
    for (long by = 0; by < rows; ++by)
      for (long bx = 0; bx < cols; ++bx) {
        if (mode_bins_[size_t(by * cols + bx)] == 0) continue;
        double s = 0;
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const long x = bx + dx, y = by + dy;
            if (x >= 0 && y >= 0 && x < cols && y < rows) s += mode_bins_[size_t(y * cols + x)];
          }
        if (s > best) best = s, best_x = bx, best_y = by;
      }
  }
  PositionEstimate e;
  double sw = 0, sx = 0, sy = 0, ss = 0;
  for (int i = 0; i < n; ++i) {
    double px, py;
    long bx, by;
    position(i, &px, &py);
    bin_of(px, py, &bx, &by);
    if (binned && (std::abs(bx - best_x) > 1 || std::abs(by - best_y) > 1)) continue;
    const double w = w_[size_t(i)];
    sw += w;
    sx += w * px;
    sy += w * py;
    if (one_d_) ss += w * x_[size_t(i)];
  }
  if (!(sw > 0)) return e;
  e.x = sx / sw;
  e.y = sy / sw;
  e.mass = sw;
  if (one_d_) e.location_id = ss / sw;
  double var = 0;
  for (int i = 0; i < n; ++i) {
    double px, py;
    long bx, by;
    position(i, &px, &py);
    bin_of(px, py, &bx, &by);
    if (binned && (std::abs(bx - best_x) > 1 || std::abs(by - best_y) > 1)) continue;
    var += w_[size_t(i)] * ((px - e.x) * (px - e.x) + (py - e.y) * (py - e.y));
  }
  e.spread = std::sqrt(var / sw);
  return e;
}

}  // namespace slowmark::binary
