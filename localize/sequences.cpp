#include "localize/sequences.h"

#include "core/options.h"

namespace slowmark {

void SplitOptions::Check() const {
  CheckOption(blocks >= 2 && blocks <= 100000, "SplitOptions", "blocks", "must be 2..100000", blocks);
  CheckOption(validation_every >= 2 && validation_every <= blocks, "SplitOptions", "validation_every",
              "must be in 2..blocks", validation_every);
}

std::vector<std::pair<size_t, size_t>> ConsecutiveRuns(const std::vector<long>& frames) {
  std::vector<std::pair<size_t, size_t>> runs;
  size_t start = 0;
  for (size_t i = 1; i <= frames.size(); ++i)
    if (i == frames.size() || frames[i] != frames[i - 1] + 1) {
      if (i > start) runs.push_back({start, i});
      start = i;
    }
  return runs;
}

std::vector<bool> ValidationMask(size_t samples, const SplitOptions& options) {
  options.Check();
  std::vector<bool> mask(samples, false);
  for (size_t i = 0; i < samples; ++i) {
    const int b = int(i * size_t(options.blocks) / samples);
    mask[i] = b % options.validation_every == options.validation_every / 2;
  }
  return mask;
}

}  // namespace slowmark
