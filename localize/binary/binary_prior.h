// BinaryPrior: binary-code retrieval + particle filter as the coarse position prior of the
// fusion (issue 6 §6, docs/design.md §5 localize; ICRA 2010).
//
// Training (`slowmark map`): GIST of every panorama of a mapping recording (the yaw-invariant
// sector variant by default, since a mower meets each place at every heading), an encoder
// (semantic hashing by default, or LSH) trained on them, and a 2D cell binary map built from the
// codes and the frames' truth positions. Frames without truth are used for the encoder only.
//
// Localization (`slowmark localize --prior binary`): a BinaryPriorTracker per recording runs the
// particle filter frame by frame, with odometry increments when the recording has odometry and
// optical-flow motion bits otherwise, and returns an (x, y) estimate with its spread — or
// nothing while the particles have not converged (spread > max_spread, mode mass < min_mass,
// or fewer than warmup_frames frames seen).
//
// Model folder (core/model_folder.h format, type "binary-prior"): model.json holds the options and
// per-object metadata ("encoder", "map"); arrays.bin the encoder's matrices and the map's codes,
// places and geometry. Save/Load is bit-exact.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>

#include "core/recording.h"
#include "localize/binary/gist.h"
#include "localize/binary/lsh.h"
#include "localize/binary/optical_flow_motion.h"
#include "localize/binary/particle_filter.h"
#include "localize/binary/rbm.h"

namespace slowmark::binary {

inline constexpr const char* kBinaryPriorModelType = "binary-prior";

struct BinaryPriorOptions {
  GistOptions gist = [] { GistOptions g; g.sectors = 8; return g; }();  // yaw-invariant GIST
  std::string encoder = "semantic";   // "semantic" (DBN) or "lsh"
  SemanticHashingOptions semantic;    // used when encoder == "semantic"
  LshOptions lsh;                     // used when encoder == "lsh"
  BinaryMapOptions map;               // cell map (bits is set from the encoder)
  ParticleFilterOptions filter;
  OpticalFlowMotionOptions motion;    // motion bits when there is no odometry
  double max_spread = 1.5;            // m, larger spreads give no estimate
  double min_mass = 0.3;              // share of the particle weight in the mode, 0..1
  int warmup_frames = 10;             // frames before the first estimate (max 1000000)
  void Check() const;
};

struct PriorEstimate {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, world frame
  double spread = 0;                                    // m, RMS of the particles around it
  double mass = 0;                                      // share of the weight, 0..1
};

struct BinaryPriorTrainReport {
  int frames = 0, mapped_frames = 0;   // GIST computed / with truth
  int known_cells = 0;
  SemanticHashingReport semantic;      // empty for LSH
  double seconds = 0;
};

class BinaryPrior {
 public:
  // From a mapping recording (panoramas + truth poses).
  static BinaryPrior Train(const Recording& mapping, const BinaryPriorOptions& options,
                           BinaryPriorTrainReport* report = nullptr);
  // From precomputed GIST rows (one per frame) and the frames' truth (nullopt: encoder only).
  static BinaryPrior Train(const Eigen::MatrixXd& gist, const std::vector<std::optional<Pose2>>& truth,
                           const BinaryPriorOptions& options, BinaryPriorTrainReport* report = nullptr);
  void Save(const std::filesystem::path& dir) const;   // atomic, replaces dir
  static BinaryPrior Load(const std::filesystem::path& dir);

  const BinaryPriorOptions& options() const { return options_; }
  const GistExtractor& gist() const { return *gist_; }
  const CodeEncoder& encoder() const { return *encoder_; }
  const BinaryMap& map() const { return *map_; }
  Code Encode(const cv::Mat& panorama) const { return encoder_->Encode(gist_->Compute(panorama)); }

 private:
  BinaryPriorOptions options_;
  std::shared_ptr<const GistExtractor> gist_;
  std::shared_ptr<const CodeEncoder> encoder_;
  std::shared_ptr<const BinaryMap> map_;
};

// Runs the prior over one recording's frames in order. Not thread-safe; one per recording.
class BinaryPriorTracker {
 public:
  // `prior` must outlive the tracker; random_seed overrides the filter's seed when non-zero.
  explicit BinaryPriorTracker(const BinaryPrior& prior, uint64_t random_seed = 0);
  // The next frame: its panorama and, when recorded, its absolute odometry pose (frames.csv
  // odom_*). Returns the estimate for this frame, or nullopt while not converged.
  std::optional<PriorEstimate> Update(const cv::Mat& panorama, const std::optional<Pose2>& odometry);
  // The same with the code and the motion already known (for experiments): odometry as above;
  // `moving` is used only when odometry is absent.
  std::optional<PriorEstimate> Update(Code code, const std::optional<Pose2>& odometry,
                                      std::optional<bool> moving);
  // The filter's estimate regardless of the gates.
  PositionEstimate RawEstimate() const { return filter_.Estimate(); }
  int frames() const { return frames_; }

 private:
  const BinaryPrior& prior_;
  ParticleFilter filter_;
  OpticalFlowMotion motion_;
  std::optional<Pose2> last_odometry_;
  int frames_ = 0;
};

}  // namespace slowmark::binary
