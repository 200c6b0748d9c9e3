#include "localize/temporal_filter.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/options.h"
#include "localize/binary/binary_map.h"
#include "localize/binary/bit_selection.h"

namespace slowmark {

void TemporalFilterOptions::Check() const {
  const char* o = "TemporalFilterOptions";
  CheckOption(particles >= 1 && particles <= 1'000'000, o, "particles", "must be in 1..1e6", particles);
  odometry.Check();
  constant_velocity.Check();
  likelihood.Check();
  CheckOption(binary_c_l > 1 && std::isfinite(binary_c_l), o, "binary_c_l", "must be > 1", binary_c_l);
  CheckOption(resample_ess_fraction >= 0 && resample_ess_fraction <= 1, o, "resample_ess_fraction",
              "must be in [0, 1]", resample_ess_fraction);
  CheckOption(reset_alpha_slow > 0 && reset_alpha_slow < reset_alpha_fast, o, "reset_alpha_slow",
              "must be in (0, reset_alpha_fast)", reset_alpha_slow);
  CheckOption(reset_alpha_fast <= 1, o, "reset_alpha_fast", "must be <= 1", reset_alpha_fast);
  CheckOption(reset_max_fraction >= 0 && reset_max_fraction <= 1, o, "reset_max_fraction", "must be in [0, 1]",
              reset_max_fraction);
  CheckOption(reset_max_fit >= 0 && reset_max_fit <= 1, o, "reset_max_fit", "must be in [0, 1]", reset_max_fit);
  CheckOption(reset_min_agreeing >= 1, o, "reset_min_agreeing", "must be >= 1", reset_min_agreeing);
  CheckOption(reset_min_frames >= 1, o, "reset_min_frames", "must be >= 1", reset_min_frames);
  CheckOption(reset_keep_heading_share >= 0 && reset_keep_heading_share <= 1, o, "reset_keep_heading_share",
              "must be in [0, 1]", reset_keep_heading_share);
  CheckOption(reset_heading_noise >= 0, o, "reset_heading_noise", "must be >= 0 rad", reset_heading_noise);
  CheckOption(agree_radius > 0, o, "agree_radius", "must be > 0 m", agree_radius);
  CheckOption(estimate_radius > 0, o, "estimate_radius", "must be > 0 m", estimate_radius);
  CheckOption(max_confident_sigma > 0, o, "max_confident_sigma", "must be > 0 m", max_confident_sigma);
}

namespace {
constexpr size_t kReservedMeasurements = 64;  // per frame without allocation
}  // namespace

TemporalFilter::TemporalFilter(const TemporalFilterOptions& options, const binary::BinaryMap* map)
    : options_(options), map_(map), random_(options.random_seed) {
  options_.Check();
  particles_.Resize(size_t(options_.particles));
  fit_.reserve(kReservedMeasurements);
  supported_.reserve(kReservedMeasurements);
  supported_fit_.reserve(kReservedMeasurements);
  likelihoods_.reserve(kReservedMeasurements);
  if (map_) code_likelihood_ = binary::LikelihoodTable(options_.binary_c_l, map_->active_bits());
}

void TemporalFilter::Initialize(const Pose2& robot_in_world, double sigma_xy, double sigma_yaw) {
  for (size_t i = 0; i < particles_.size(); ++i) {
    particles_.x[i] = robot_in_world.x + sigma_xy * random_.Normal();
    particles_.y[i] = robot_in_world.y + sigma_xy * random_.Normal();
    particles_.yaw[i] = WrapAngle(robot_in_world.yaw + sigma_yaw * random_.Normal());
  }
  particles_.SetUniformWeights();
  initialized_ = fresh_ = true;
}

void TemporalFilter::InitializeFromMeasurements(const std::vector<PositionMeasurement>& ms) {
  for (size_t i = 0; i < particles_.size(); ++i) {
    const PositionMeasurement& m = ms[random_.Below(uint32_t(ms.size()))];
    particles_.x[i] = m.position_in_world.x() + m.sigma * random_.Normal();
    particles_.y[i] = m.position_in_world.y() + m.sigma * random_.Normal();
    particles_.yaw[i] = (random_.Uniform() * 2 - 1) * kPi;
  }
  particles_.SetUniformWeights();
  initialized_ = fresh_ = true;
}

void TemporalFilter::Move(const FilterFrame& frame) {
  if (frame.odometry && last_odometry_) {
    const Pose2 step = binary::RelativePose(*last_odometry_, *frame.odometry);
    driven_since_consensus_ += std::hypot(step.x, step.y);
    SampleOdometryMotion(step, options_.odometry, &random_, &particles_);
  } else
    SampleConstantVelocityMotion(velocity_.value_or(Eigen::Vector2d::Zero()), options_.constant_velocity, &random_,
                                 &particles_);
}

void TemporalFilter::Weigh(const FilterFrame& frame) {
  likelihoods_.clear();
  for (const PositionMeasurement& m : frame.measurements) likelihoods_.emplace_back(m, options_.likelihood);
  fit_.assign(likelihoods_.size(), 0.0);
  const bool use_code = map_ && frame.code;
  const binary::Code mask = use_code ? map_->active_mask() : 0;
  const int active = use_code ? map_->active_bits() : 0;
  binary::PoseParticles& p = particles_;
  for (size_t i = 0; i < p.size(); ++i) {
    double l = 1;
    for (size_t m = 0; m < likelihoods_.size(); ++m) {
      const double lm = likelihoods_[m](p.x[i], p.y[i]);
      fit_[m] += p.w[i] * lm;  // the weights are normalized here
      l *= lm;
    }
    if (use_code) {
      const long cell = map_->CellAt(p.x[i], p.y[i]);
      const int matching = cell >= 0 && map_->known(size_t(cell))
                               ? active - __builtin_popcountll((*frame.code ^ map_->code(size_t(cell))) & mask)
                               : 0;
      l *= code_likelihood_[size_t(matching)];
    }
    p.w[i] *= l;
  }
  for (size_t m = 0; m < likelihoods_.size(); ++m) fit_[m] /= likelihoods_[m].peak();
  if (!(p.Normalize() > 0)) p.SetUniformWeights();  // cannot happen with a floor > 0; kept safe
  if (p.EffectiveSampleSize() < options_.resample_ess_fraction * double(p.size())) p.Resample(random_.Uniform());
}

void TemporalFilter::SensorReset(const std::vector<PositionMeasurement>& ms) {
  injected_ = 0;
  if (ms.empty()) return;
  double fit = 0;
  for (double f : fit_) fit += f;
  fit /= double(fit_.size());
  if (w_slow_ == 0 && w_fast_ == 0) w_slow_ = w_fast_ = fit;
  w_slow_ += options_.reset_alpha_slow * (fit - w_slow_);
  w_fast_ += options_.reset_alpha_fast * (fit - w_fast_);
  supported_.clear();
  supported_fit_.clear();
  for (size_t m = 0; m < ms.size(); ++m)
    if (ms[m].supported) {
      supported_.push_back(ms[m]);
      supported_fit_.push_back(fit_[m]);
    }
  const std::optional<MeasurementConsensus> consensus = AgreeingMeasurements(supported_, options_.agree_radius);
  if (!consensus || consensus->members < options_.reset_min_agreeing) return;  // no word either way
  double best_fit = 0;
  for (size_t m = 0; m < supported_.size() && m < 64; ++m)
    if (consensus->member_mask >> m & 1) best_fit = std::max(best_fit, supported_fit_[m]);
  if (best_fit >= options_.reset_max_fit || !(w_slow_ > 0)) {
    disagreeing_frames_ = 0;
    return;
  }
  const Eigen::Vector2d& at = consensus->measurement.position_in_world;
  const bool moved_with_odometry =
      disagreeing_frames_ > 0 && (at - last_consensus_).norm() <= options_.agree_radius + driven_since_consensus_;
  disagreeing_frames_ = moved_with_odometry ? disagreeing_frames_ + 1 : 1;
  last_consensus_ = at;
  driven_since_consensus_ = 0;
  if (disagreeing_frames_ < options_.reset_min_frames) return;
  const double share = std::min(options_.reset_max_fraction, std::max(0.0, 1 - w_fast_ / w_slow_));
  const int count = int(std::lround(share * double(particles_.size())));
  const PositionMeasurement& c = consensus->measurement;
  const double mean_w = 1.0 / double(particles_.size());
  for (int k = 0; k < count; ++k) {
    const size_t i = random_.Below(uint32_t(particles_.size()));
    particles_.x[i] = c.position_in_world.x() + c.sigma * random_.Normal();
    particles_.y[i] = c.position_in_world.y() + c.sigma * random_.Normal();
    particles_.yaw[i] = random_.Uniform() < options_.reset_keep_heading_share
                            ? WrapAngle(heading_ + options_.reset_heading_noise * random_.Normal())
                            : (random_.Uniform() * 2 - 1) * kPi;
    particles_.w[i] = mean_w;
  }
  particles_.Normalize();
  injected_ = count;
}

double TemporalFilter::ModeHeading() const {
  // A reference heading: the circular mean over up to 64 evenly spaced particles of the mode
  // block; then the weighted mean of every mode particle's heading difference to it (no sin
  // and cos per particle).
  const binary::PoseParticles& p = particles_;
  const size_t stride = std::max<size_t>(1, p.size() / 64);
  double s = 0, co = 0;
  for (size_t i = 0; i < p.size(); i += stride) {
    if (!mode_.Contains(p.x[i], p.y[i])) continue;
    s += p.w[i] * std::sin(p.yaw[i]);
    co += p.w[i] * std::cos(p.yaw[i]);
  }
  const double reference = s == 0 && co == 0 ? 0.0 : std::atan2(s, co);
  double sw = 0, sd = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!mode_.Contains(p.x[i], p.y[i])) continue;
    double d = p.yaw[i] - reference;
    d = d > kPi ? d - 2 * kPi : d <= -kPi ? d + 2 * kPi : d;
    sw += p.w[i];
    sd += p.w[i] * d;
  }
  return sw > 0 ? WrapAngle(reference + sd / sw) : reference;
}

FilteredPose TemporalFilter::Estimate() {
  const binary::PoseParticles& p = particles_;
  const binary::ModeCluster c = mode_.Find(p.x.data(), p.y.data(), p.w.data(), p.size(), options_.estimate_radius);
  FilteredPose e;
  e.robot_in_world = {c.x, c.y, ModeHeading()};
  e.covariance << c.cxx, c.cxy, c.cxy, c.cyy;
  e.sigma = c.spread;
  e.mass = c.mass;
  e.low_confidence = c.spread > options_.max_confident_sigma;
  e.injected = injected_;
  return e;
}

std::optional<FilteredPose> TemporalFilter::Step(const FilterFrame& frame) {
  if (!initialized_) {
    last_odometry_ = frame.odometry;
    if (frame.measurements.empty()) return std::nullopt;
    InitializeFromMeasurements(frame.measurements);
  } else if (!fresh_) {
    Move(frame);
  }
  fresh_ = false;
  last_odometry_ = frame.odometry;
  Weigh(frame);
  SensorReset(frame.measurements);
  const FilteredPose e = Estimate();
  const Eigen::Vector2d position(e.robot_in_world.x, e.robot_in_world.y);
  if (last_position_) velocity_ = position - *last_position_;
  last_position_ = position;
  heading_ = e.robot_in_world.yaw;
  return e;
}

}  // namespace slowmark
