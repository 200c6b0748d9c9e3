#include "poses/colmap_mapping.h"

#include <algorithm>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "poses/colmap_model.h"
#include "poses/colmap_runner.h"

namespace slowmark {

namespace fs = std::filesystem;

namespace {

// Runs one COLMAP command with a progress bar fed from its output; returns its exit status.
int RunStageStatus(const std::string& label, const std::string& command,
                   const std::vector<std::string>& args, long total,
                   const ColmapPosesOptions& options, const ColmapWork& work,
                   const ProgressOptions& progress_options) {
  ColmapRunnerOptions runner;
  runner.executable = options.colmap;
  runner.log_file = work.log;
  Progress progress(label, total, progress_options);
  const int status = RunColmap(command, args, runner, [&](const std::string& line) {
    long done = 0, of = 0;
    if (ParseColmapProgress(line, &done, &of) && done > progress.done())
      progress.Advance(std::min(done, total) - progress.done());
  });
  progress.Finish();
  return status;
}

// As RunStageStatus; throws on failure.
void RunStage(const std::string& label, const std::string& command,
              const std::vector<std::string>& args, long total, const ColmapPosesOptions& options,
              const ColmapWork& work, const ProgressOptions& progress_options) {
  const int status = RunStageStatus(label, command, args, total, options, work, progress_options);
  if (status != 0)
    throw Error("COLMAP " + command + " failed (exit status " + std::to_string(status) +
                "); its log: " + work.log.string());
}

std::string Threads(const ColmapPosesOptions& options) { return std::to_string(options.num_threads); }

// The sub-model (sparse/0, sparse/1, ...) with the most registered images, or none.
std::optional<fs::path> LargestModel(const fs::path& sparse, size_t* registered) {
  std::optional<fs::path> best;
  *registered = 0;
  if (!fs::is_directory(sparse)) return best;
  for (const auto& entry : fs::directory_iterator(sparse)) {
    if (!entry.is_directory()) continue;
    const size_t n = ReadColmapModel(entry.path()).images.size();
    if (n > *registered) {
      *registered = n;
      best = entry.path();
    }
  }
  return best;
}

std::optional<fs::path> Map(const ColmapInput& input, bool forward, const fs::path& sparse,
                            const ColmapPosesOptions& options, const ColmapWork& work,
                            const ProgressOptions& progress, size_t* registered) {
  fs::create_directories(sparse);
  std::vector<std::string> args = {
      "--database_path", work.database.string(), "--image_path", work.images.string(),
      "--output_path", sparse.string(), "--Mapper.num_threads", Threads(options)};
  if (options.fix_intrinsics)
    args.insert(args.end(), {"--Mapper.ba_refine_focal_length", "0",
                             "--Mapper.ba_refine_principal_point", "0",
                             "--Mapper.ba_refine_extra_params", "0"});
  if (forward) {
    std::ostringstream angle;
    angle << ForwardInit::kMinTriAngle;
    std::ostringstream motion;
    motion << ForwardInit::kMaxForwardMotion;
    args.insert(args.end(), {"--Mapper.init_min_tri_angle", angle.str(),
                             "--Mapper.init_max_forward_motion", motion.str(),
                             "--Mapper.init_min_num_inliers",
                             std::to_string(ForwardInit::kMinNumInliers)});
  }
  // The mapper exits non-zero when it finds no initial pair: that is "no model", and the
  // caller may retry; its reason stays in the log.
  RunStageStatus(forward ? "COLMAP mapping (forward-motion init)" : "COLMAP mapping", "mapper",
                 args, long(input.images.size()), options, work, progress);
  return LargestModel(sparse, registered);
}

}  // namespace

void ExtractAndMatch(const ColmapInput& input, const ColmapPosesOptions& options,
                     const ColmapWork& work, const ProgressOptions& progress) {
  const long n = long(input.images.size());
  RunStage("COLMAP features", "feature_extractor",
           {"--database_path", work.database.string(), "--image_path", work.images.string(),
            "--ImageReader.camera_model", input.colmap_model, "--ImageReader.single_camera", "1",
            "--ImageReader.camera_params", input.ColmapParamsText(), "--SiftExtraction.use_gpu",
            "0", "--SiftExtraction.num_threads", Threads(options)},
           n, options, work, progress);
  std::vector<std::string> match = {
      "--database_path", work.database.string(), "--SiftMatching.use_gpu", "0",
      "--SiftMatching.num_threads", Threads(options), "--SequentialMatching.overlap",
      std::to_string(options.overlap * input.views_per_frame),
      "--SequentialMatching.loop_detection", options.vocab_tree.empty() ? "0" : "1"};
  if (!options.vocab_tree.empty())
    match.insert(match.end(), {"--SequentialMatching.vocab_tree_path", options.vocab_tree.string()});
  RunStage("COLMAP matching", "sequential_matcher", match, n, options, work, progress);
}

MappedModel MapWithRetry(const ColmapInput& input, const ColmapPosesOptions& options,
                         const ColmapWork& work, const ProgressOptions& progress) {
  MappedModel out;
  size_t registered = 0, forward_registered = 0;
  std::optional<fs::path> model;
  if (options.init != "forward") {
    model = Map(input, false, work.sparse / "default", options, work, progress, &registered);
    out.init = "default";
  }
  const bool retry = options.init == "forward" ||
                     (options.init == "auto" && registered * 2 < input.images.size());
  if (retry) {
    const auto forward =
        Map(input, true, work.sparse / "forward", options, work, progress, &forward_registered);
    if (forward && forward_registered > registered) {
      model = forward;
      out.init = "forward";
    }
  }
  if (!model)
    throw Error("COLMAP registered no image (no initial pair found). Its log: " +
                work.log.string() + ". Try --init forward, a larger --overlap, or more texture.");
  out.folder = *model;
  return out;
}

}  // namespace slowmark
