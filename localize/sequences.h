// Sequences and the mapping recording's training/validation split.
//
// SFA learns from temporal continuity, so samples are grouped into sequences of consecutive
// frame ids; derivatives are never taken across a gap. For each estimator's validation error
// (ICIAP §3.3: the fusion weights) the estimator's own samples, in frame order, are cut into
// `blocks` contiguous blocks of equal count and every `validation_every`-th block (starting at
// block validation_every/2) is held out from training: interleaved blocks cover the garden
// better than one tail. Blocks are cut over the samples, not over the recording's frames: a
// landmark seen on one stretch of a border run only would otherwise get no held-out sample.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace slowmark {

struct SplitOptions {
  int blocks = 10;           // contiguous blocks of the mapping recording (max 100000)
  int validation_every = 5;  // hold out blocks k with k % validation_every == validation_every / 2
  void Check() const;
};

// Runs of consecutive frame ids in `frames` (sorted ascending), as index ranges [begin, end).
std::vector<std::pair<size_t, size_t>> ConsecutiveRuns(const std::vector<long>& frames);

// True for the samples (`samples` of them, in frame order) that are held out for validation.
std::vector<bool> ValidationMask(size_t samples, const SplitOptions& options);

}  // namespace slowmark
