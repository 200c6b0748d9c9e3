#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "core/options.h"

namespace slowmark {

void ProgressOptions::Check() const {
  CheckOption(plain_interval_s >= 0, "ProgressOptions", "plain_interval_s", "must be >= 0",
              plain_interval_s);
  CheckOption(force_mode >= 0 && force_mode <= 2, "ProgressOptions", "force_mode",
              "must be 0, 1 or 2", force_mode);
}

ProgressOptions& DefaultProgressOptions() {
  static ProgressOptions options;
  return options;
}

Progress::Progress(std::string label, long total, ProgressOptions options)
    : label_(std::move(label)), total_(total), options_(options) {
  options_.Check();
  if (options_.force_mode == 0) {
    bar_ = isatty(fileno(options_.stream)) != 0;
  } else {
    bar_ = options_.force_mode == 1;
  }
  start_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  Finish();
}

void Progress::Advance(long n) {
  done_ += n;
  if (options_.quiet) return;
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double interval = bar_ ? 0.1 : options_.plain_interval_s;
  if (now - last_draw_s_.load() < interval) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_ || now - last_draw_s_.load() < interval) return;
  last_draw_s_ = now;
  Draw(false);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (options_.quiet) return;
  Draw(true);
}

void Progress::Draw(bool final_line) {
  const long done = done_.load();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ > 0 ? std::min(1.0, double(done) / double(total_)) : 1.0;
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = (rate > 0 && total_ > done) ? (total_ - done) / rate : 0.0;
  if (bar_) {
    const int width = 30;
    const int filled = int(std::round(frac * width));
    std::string bar(filled, '#');
    bar.append(width - filled, '.');
    std::fprintf(options_.stream, "\r%s [%s] %ld/%ld %.1f/s ETA %.0fs\033[K", label_.c_str(),
                 bar.c_str(), done, total_, rate, eta);
    if (final_line) std::fprintf(options_.stream, "\n");
  } else {
    std::fprintf(options_.stream, "%s: %ld/%ld (%.0f%%) %.1f/s, %s %.0fs\n", label_.c_str(), done,
                 total_, 100.0 * frac, rate, final_line ? "took" : "ETA",
                 final_line ? elapsed : eta);
  }
  std::fflush(options_.stream);
}

}  // namespace slowmark
