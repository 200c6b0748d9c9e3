// The whole slowmark pipeline on a simulated garden, as `slowmark demo` runs it (README):
//   simulate a mapping recording with anchors and a test recording without them -> preview ->
//   anchors -> define one landmark per anchor -> label -> train the landmark detector ->
//   map (landmark-SFA with the binary-code prior, and the Fourier-SFA baseline) -> localize
//   (landmarks alone with the temporal filter beside them, and landmarks gated and filled by the
//   prior) -> evaluate -> report.
// The demo plays the user once: it "draws" each landmark's box in one frame — the frame where
// the landmark's tag is detected largest, with the box taken from the simulator's truth — which
// is the single manual step of the method (ICIAP §3.1, mode (a)).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "localize/evaluation.h"

namespace slowmark {

struct DemoOptions {
  std::string scene = "small";
  int mapping_frames = 1500;           // random traversal with anchors (max 1000000)
  std::string test_trajectory = "grid";
  int test_frames = 0;                 // 0 = every grid position (max 1000000)
  std::string condition = "sunny";
  uint64_t random_seed = 1;
  int samples = 1;                     // simulator supersampling (1 = fast)
  int width = 1440;                    // panorama width, px (height = width / 6)
  bool fourier_baseline = true;        // also map and localize with Fourier-SFA
  bool binary_prior = true;            // also build the binary-code prior and localize with it
  bool filter = true;                  // also run the temporal filter ("filtered" rows, issue 26)
  void Check() const;
};

struct DemoResult {
  Metrics metrics;
  std::string table;                   // markdown, ICIAP Table 1 layout
  Metrics metrics_prior;               // landmarks with the binary prior (when binary_prior)
  std::string table_prior;
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::filesystem::path report;        // report.md
};

// Runs everything into a folder built beside `out`, then moves it into place (replacing `out`). Throws Error on any failing stage.
DemoResult RunDemo(const DemoOptions& options, const std::filesystem::path& out);

}  // namespace slowmark
