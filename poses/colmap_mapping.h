// Stage 2 of `slowmark poses colmap` (poses/colmap_poses.h): COLMAP's feature extraction,
// sequential matching and mapping on the CPU, each a child process (poses/colmap_runner.h) with a
// progress bar fed from its output. A robot driving forward often defeats the mapper's default
// initialisation; MapWithRetry then maps again with ForwardInit's settings and keeps the model
// that registers more images.
#pragma once

#include <filesystem>
#include <string>

#include "core/progress.h"
#include "poses/colmap_input.h"
#include "poses/colmap_poses.h"

namespace slowmark {

// The working folder of one run: the prepared images, COLMAP's database, its sparse models
// and its log.
struct ColmapWork {
  std::filesystem::path dir, images, database, sparse, log;
};

// Feature extraction (one shared camera, input.colmap_model with its parameters) and
// sequential matching (options.overlap frames, loop detection with options.vocab_tree). Throws
// Error naming COLMAP's log when a command fails.
void ExtractAndMatch(const ColmapInput& input, const ColmapPosesOptions& options, const ColmapWork& work,
                     const ProgressOptions& progress);

struct MappedModel {
  std::filesystem::path folder;  // the sub-model with the most registered images
  std::string init;              // "default" or "forward": the mapper initialisation it came from
};

// Maps with the default initialisation, and again for forward motion when that registers under
// half of the images (options.init "auto"; "forward": only that). Throws Error naming COLMAP's log
// when no model registers any image.
MappedModel MapWithRetry(const ColmapInput& input, const ColmapPosesOptions& options, const ColmapWork& work,
                         const ProgressOptions& progress);

}  // namespace slowmark
