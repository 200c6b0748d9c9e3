// Runs the built slowmark binary (SLOWMARK_BIN, set by slowmark_add_test) and captures
// its exit code, stdout and stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/core/test_dir.h"

namespace slowmark::testing {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
  std::vector<std::string> ErrLines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
};

inline std::filesystem::path SlowmarkBinary() {
  const char* bin = std::getenv("SLOWMARK_BIN");
  return std::filesystem::path(bin ? bin : "build/bin") / "slowmark";
}

// `args` is appended to the command line as is (quote paths with spaces yourself). With `cwd`,
// the command runs there (relative paths in `args` are then inside it).
inline CliResult RunSlowmark(const std::string& args, const std::filesystem::path& scratch,
                             const std::filesystem::path& cwd = {}) {
  const std::filesystem::path out = scratch / "cli_stdout.txt", err = scratch / "cli_stderr.txt";
  const std::string bin = std::filesystem::absolute(SlowmarkBinary()).string();
  const std::string command = (cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ") + "'" + bin + "' " +
                              args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

}  // namespace slowmark::testing
