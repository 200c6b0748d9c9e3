// Runs the `colmap` command as a child process (docs/design.md §5, poses; issue 23 §2).
//
// Contract:
//   * COLMAP is started with posix_spawnp and an argument vector, never through a shell, so no
//     path or option is ever interpreted by one.
//   * Its standard output and error are merged, appended to a log file (kept beside the
//     results, so a failed reconstruction can be read afterwards) and passed line by line to
//     a callback (used for progress bars).
//   * Feature extraction and matching are run on the CPU (COLMAP's SiftGPU needs a GPU and a
//     display): callers pass --SiftExtraction.use_gpu 0 / --SiftMatching.use_gpu 0.
// Tested against Debian 12's colmap 3.8.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace slowmark {

struct ColmapRunnerOptions {
  std::string executable = "colmap";  // a name looked up on PATH, or a path
  std::filesystem::path log_file;     // appended to; required
  void Check() const;                 // throws UsageError
};

// The first line of `colmap help` (e.g. "COLMAP 3.8 -- Structure-from-Motion and ..."), or
// nullopt when the executable cannot be started.
std::optional<std::string> ColmapVersion(const std::string& executable = "colmap");

// Throws Error with what to install when `executable` cannot be started.
void RequireColmap(const std::string& executable = "colmap");

// Runs `<executable> <command> <args...>` and waits. Every output line goes to the log and
// to `on_line` (may be empty). Returns COLMAP's exit status (0 = success; a signal number
// is returned as 128 + signal). Throws Error when the process cannot be started.
int RunColmap(const std::string& command, const std::vector<std::string>& args,
              const ColmapRunnerOptions& options,
              const std::function<void(const std::string&)>& on_line = {});

// Parses COLMAP 3.8 progress lines: "Processed file [12/51]" (extraction),
// "Matching image [12/51]" (sequential matching), "Registering image #12 (7)" (mapping:
// the count in brackets is the number registered so far). Returns true and sets done/total
// (total = 0 when the line gives none).
bool ParseColmapProgress(const std::string& line, long* done, long* total);

}  // namespace slowmark
