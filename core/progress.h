// Progress reporting for long work (docs/design.md §1: every long step shows progress).
//
// On a terminal (stderr is a tty) it draws a one-line bar with rate and ETA; otherwise
// it prints a plain line at most every `plain_interval_s` seconds (for CI logs);
// with quiet = true it prints nothing. Thread-safe: Advance() may be called from
// parallel_for_ workers.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace slowmark {

struct ProgressOptions {
  bool quiet = false;               // print nothing at all
  double plain_interval_s = 5.0;    // seconds between plain lines when not on a terminal
  int force_mode = 0;               // 0 = auto-detect tty, 1 = bar, 2 = plain (for tests)
  std::FILE* stream = stderr;       // where to print
  void Check() const;
};

class Progress {
 public:
  Progress(std::string label, long total, ProgressOptions options = {});
  ~Progress();  // finishes the line if Finish() was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(long n = 1);
  void Finish();
  long done() const { return done_.load(); }

 private:
  void Draw(bool final_line);

  std::string label_;
  long total_;
  ProgressOptions options_;
  bool bar_ = false;
  bool finished_ = false;
  std::atomic<long> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<double> last_draw_s_{0};  // seconds since start_ of the last line drawn
};

// Process-wide default used by verbs: set once from --quiet.
ProgressOptions& DefaultProgressOptions();

}  // namespace slowmark
