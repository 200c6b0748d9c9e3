#include "localize/binary/binary_prior.h"

#include <chrono>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "localize/binary/bit_selection.h"
#include "localize/binary/encoder_factory.h"

namespace slowmark::binary {
namespace {

nlohmann::json GistJson(const GistOptions& g) {
  return {{"width", g.width}, {"height", g.height}, {"scales", g.scales},
          {"orientations", g.orientations}, {"grid_rows", g.grid_rows},
          {"grid_cols", g.grid_cols}, {"sectors", g.sectors}, {"prefilter_fc", g.prefilter_fc},
          {"boundary_extension", g.boundary_extension}, {"circular", g.circular}};
}

nlohmann::json FilterJson(const ParticleFilterOptions& f) {
  return {{"particles", f.particles}, {"c_l", f.c_l},
          {"resample_ess_fraction", f.resample_ess_fraction},
          {"reset_fraction", f.reset_fraction}, {"reset_max_radius", f.reset_max_radius},
          {"odometry_distance_noise", f.odometry_distance_noise},
          {"odometry_min_noise", f.odometry_min_noise},
          {"odometry_yaw_noise", f.odometry_yaw_noise}, {"motion_bit_step", f.motion_bit_step},
          {"motion_bit_step_noise", f.motion_bit_step_noise},
          {"motion_bit_yaw_noise", f.motion_bit_yaw_noise}, {"still_noise", f.still_noise},
          {"estimate_radius", f.estimate_radius}, {"random_seed", f.random_seed}};
}

nlohmann::json MotionJson(const OpticalFlowMotionOptions& m) {
  return {{"width", m.width}, {"height", m.height}, {"threshold", m.threshold},
          {"remove_rotation", m.remove_rotation}, {"levels", m.levels}, {"window", m.window}};
}

template <typename T>
void Read(const ModelReader& r, const nlohmann::json& o, const char* key, T* value) {
  *value = r.Meta<T>(o, key);
}

}  // namespace

void BinaryPriorOptions::Check() const {
  gist.Check();
  CheckOption(encoder == "semantic" || encoder == "lsh", "BinaryPriorOptions", "encoder",
              "must be semantic or lsh", encoder);
  if (encoder == "semantic") semantic.Check();
  else lsh.Check();
  map.Check();
  filter.Check();
  motion.Check();
  CheckOption(max_spread > 0, "BinaryPriorOptions", "max_spread", "must be > 0", max_spread);
  CheckOption(min_mass >= 0 && min_mass <= 1, "BinaryPriorOptions", "min_mass",
              "must be in [0, 1]", min_mass);
  CheckOption(warmup_frames >= 0 && warmup_frames <= kMaxFrames, "BinaryPriorOptions", "warmup_frames", "must be 0..1000000",
              warmup_frames);
}

BinaryPrior BinaryPrior::Train(const Recording& mapping, const BinaryPriorOptions& options,
                               BinaryPriorTrainReport* report) {
  options.Check();
  const Eigen::MatrixXd gist = ComputeRecordingGist(mapping, options.gist, "binary prior: gist");
  std::vector<std::optional<Pose2>> truth;
  for (const FrameRecord& f : mapping.frames) truth.push_back(f.truth);
  return Train(gist, truth, options, report);
}

BinaryPrior BinaryPrior::Train(const Eigen::MatrixXd& gist,
                               const std::vector<std::optional<Pose2>>& truth,
                               const BinaryPriorOptions& options, BinaryPriorTrainReport* report) {
  options.Check();
  const auto begin = std::chrono::steady_clock::now();
  BinaryPrior prior;
  prior.options_ = options;
  prior.gist_ = std::make_shared<GistExtractor>(options.gist);
  if (gist.cols() != prior.gist_->dimension() || long(truth.size()) != gist.rows())
    throw Error("BinaryPrior::Train: need one GIST row of dimension " +
                std::to_string(prior.gist_->dimension()) + " per frame");
  BinaryPriorTrainReport local;
  BinaryPriorTrainReport& rep = report ? *report : local;
  rep.frames = int(gist.rows());
  if (options.encoder == "semantic") {
    prior.encoder_ = std::make_shared<SemanticHasher>(
        SemanticHasher::Train(gist, options.semantic, &rep.semantic));
  } else {
    prior.encoder_ = std::make_shared<LshHasher>(LshHasher::Train(gist, options.lsh));
  }
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> positions;
  for (long i = 0; i < gist.rows(); ++i) {
    if (!truth[size_t(i)]) continue;
    codes.push_back(prior.encoder_->Encode(gist.row(i).transpose()));
    positions.emplace_back(truth[size_t(i)]->x, truth[size_t(i)]->y);
  }
  if (codes.empty()) throw Error("BinaryPrior::Train: no frame of the mapping run has truth");
  BinaryMapOptions mo = options.map;
  mo.bits = prior.encoder_->bits();
  mo.lsh_tables = options.encoder == "lsh" ? options.lsh.tables : 0;
  prior.options_.map = mo;
  prior.map_ = std::make_shared<BinaryMap>(BinaryMap::FromCells(codes, positions, mo));
  rep.mapped_frames = int(codes.size());
  rep.known_cells = int(prior.map_->known_places().size());
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return prior;
}

void BinaryPrior::Save(const std::filesystem::path& dir) const {
  ModelWriter w(kBinaryPriorModelType);
  w.meta()["options"] = {{"gist", GistJson(options_.gist)},
                         {"encoder", options_.encoder},
                         {"filter", FilterJson(options_.filter)},
                         {"motion", MotionJson(options_.motion)},
                         {"max_spread", options_.max_spread},
                         {"min_mass", options_.min_mass},
                         {"warmup_frames", options_.warmup_frames}};
  encoder_->Write(w, "encoder");
  map_->Write(w, "map");
  w.Save(dir, true);
}

BinaryPrior BinaryPrior::Load(const std::filesystem::path& dir) {
  const ModelReader r = ModelReader::Load(dir);
  r.RequireType(kBinaryPriorModelType);
  BinaryPrior prior;
  BinaryPriorOptions& o = prior.options_;
  const auto opts = r.Meta<nlohmann::json>(r.meta(), "options");
  const auto g = r.Meta<nlohmann::json>(opts, "gist");
  Read(r, g, "width", &o.gist.width);
  Read(r, g, "height", &o.gist.height);
  Read(r, g, "scales", &o.gist.scales);
  Read(r, g, "orientations", &o.gist.orientations);
  Read(r, g, "grid_rows", &o.gist.grid_rows);
  Read(r, g, "grid_cols", &o.gist.grid_cols);
  Read(r, g, "sectors", &o.gist.sectors);
  Read(r, g, "prefilter_fc", &o.gist.prefilter_fc);
  Read(r, g, "boundary_extension", &o.gist.boundary_extension);
  Read(r, g, "circular", &o.gist.circular);
  Read(r, opts, "encoder", &o.encoder);
  const auto f = r.Meta<nlohmann::json>(opts, "filter");
  Read(r, f, "particles", &o.filter.particles);
  Read(r, f, "c_l", &o.filter.c_l);
  Read(r, f, "resample_ess_fraction", &o.filter.resample_ess_fraction);
  Read(r, f, "reset_fraction", &o.filter.reset_fraction);
  Read(r, f, "reset_max_radius", &o.filter.reset_max_radius);
  Read(r, f, "odometry_distance_noise", &o.filter.odometry_distance_noise);
  Read(r, f, "odometry_min_noise", &o.filter.odometry_min_noise);
  Read(r, f, "odometry_yaw_noise", &o.filter.odometry_yaw_noise);
  Read(r, f, "motion_bit_step", &o.filter.motion_bit_step);
  Read(r, f, "motion_bit_step_noise", &o.filter.motion_bit_step_noise);
  Read(r, f, "motion_bit_yaw_noise", &o.filter.motion_bit_yaw_noise);
  Read(r, f, "still_noise", &o.filter.still_noise);
  Read(r, f, "estimate_radius", &o.filter.estimate_radius);
  Read(r, f, "random_seed", &o.filter.random_seed);
  const auto m = r.Meta<nlohmann::json>(opts, "motion");
  Read(r, m, "width", &o.motion.width);
  Read(r, m, "height", &o.motion.height);
  Read(r, m, "threshold", &o.motion.threshold);
  Read(r, m, "remove_rotation", &o.motion.remove_rotation);
  Read(r, m, "levels", &o.motion.levels);
  Read(r, m, "window", &o.motion.window);
  Read(r, opts, "max_spread", &o.max_spread);
  Read(r, opts, "min_mass", &o.min_mass);
  Read(r, opts, "warmup_frames", &o.warmup_frames);
  prior.encoder_ = std::shared_ptr<const CodeEncoder>(ReadEncoder(r, "encoder"));
  prior.map_ = std::make_shared<BinaryMap>(BinaryMap::Read(r, "map"));
  o.map = prior.map_->options();
  if (o.encoder == "lsh") {
    const auto* lsh = dynamic_cast<const LshHasher*>(prior.encoder_.get());
    if (lsh) o.lsh = lsh->options();
  } else {
    o.semantic.bits = prior.encoder_->bits();
  }
  try {
    o.Check();
  } catch (const UsageError& e) {
    throw Error((dir / "model.json").string() + ": " + e.what());
  }
  prior.gist_ = std::make_shared<GistExtractor>(o.gist);
  if (prior.encoder_->input_dimension() != prior.gist_->dimension() ||
      prior.encoder_->bits() != prior.map_->bits() || prior.encoder_->kind() != o.encoder)
    throw Error((dir / "model.json").string() + ": encoder, GIST and map do not fit together");
  return prior;
}

BinaryPriorTracker::BinaryPriorTracker(const BinaryPrior& prior, uint64_t random_seed)
    : prior_(prior),
      filter_(prior.map(), [&] {
        ParticleFilterOptions o = prior.options().filter;
        if (random_seed != 0) o.random_seed = random_seed;
        return o;
      }()),
      motion_(prior.options().motion) {}

std::optional<PriorEstimate> BinaryPriorTracker::Update(const cv::Mat& panorama,
                                                        const std::optional<Pose2>& odometry) {
  std::optional<bool> moving;
  if (!odometry) moving = motion_.Update(panorama);
  return Update(prior_.Encode(panorama), odometry, moving);
}

std::optional<PriorEstimate> BinaryPriorTracker::Update(Code code,
                                                        const std::optional<Pose2>& odometry,
                                                        std::optional<bool> moving) {
  if (frames_ > 0) {
    MotionInput motion;
    if (odometry && last_odometry_) motion.odometry_delta = RelativePose(*last_odometry_, *odometry);
    else motion.moving = moving;
    filter_.Motion(motion);
  }
  last_odometry_ = odometry;
  filter_.Perception(code);
  filter_.SensorReset(code);
  ++frames_;
  const PositionEstimate e = filter_.Estimate();
  const BinaryPriorOptions& o = prior_.options();
  if (frames_ < o.warmup_frames || e.spread > o.max_spread || e.mass < o.min_mass)
    return std::nullopt;
  return PriorEstimate{Eigen::Vector2d(e.x, e.y), e.spread, e.mass};
}

}  // namespace slowmark::binary
