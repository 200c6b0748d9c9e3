// Small simulated recordings for the anchors and landmarks tests, rendered once per machine
// and shared by the test processes (ctest runs each TEST in its own process).
//
// SimRecording(options) renders with sim::Simulate into a cache folder under the system temp
// directory, keyed by the options; concurrent renders of the same key are safe (each renders
// into its own folder and the first rename wins).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "tools/simgarden/simulate.h"

namespace slowmark::testing {

inline sim::SimulateOptions SmallSimOptions(const std::string& trajectory, int frames, bool anchors,
                                            uint64_t seed = 3) {
  sim::SimulateOptions o;
  o.scene = "sim18";
  o.trajectory = trajectory;
  o.frames = frames;
  o.anchors = anchors;
  o.samples = 1;
  o.random_seed = seed;
  return o;
}

inline std::filesystem::path SimRecording(const sim::SimulateOptions& options) {
  std::ostringstream key;
  key << options.scene << "_" << options.trajectory << "_" << options.frames << "_" << options.anchors << "_"
      << options.condition << "_" << options.random_seed << "_" << options.samples << "_" << options.width << "x"
      << options.height << "_v1";
  const std::filesystem::path root = std::filesystem::temp_directory_path() / "slowmark_test_sims";
  const std::filesystem::path target = root / key.str();
  if (std::filesystem::exists(target / "frames.csv")) return target;
  std::filesystem::create_directories(root);
  const std::filesystem::path mine = root / (key.str() + ".tmp" + std::to_string(getpid()));
  std::filesystem::remove_all(mine);
  sim::Simulate(options, mine);
  std::error_code ec;
  std::filesystem::rename(mine, target, ec);  // fails when another process won the race
  if (ec) std::filesystem::remove_all(mine);
  return target;
}

}  // namespace slowmark::testing
