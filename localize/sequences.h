// Sequences and the mapping recording's training/validation split.
//
// SFA learns from temporal continuity, so samples are grouped into sequences of consecutive
// frame ids; derivatives are never taken across a gap. For each estimator's validation error
// (ICIAP §3.3: the fusion weights) the mapping recording is cut into `blocks` contiguous
// blocks of frames and every `validation_every`-th block (starting at block validation_every/2)
// is held out from training: interleaved blocks cover the garden better than one tail.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace slowmark {

struct SplitOptions {
  int blocks = 10;           // contiguous blocks of the mapping recording
  int validation_every = 5;  // hold out blocks k with k % validation_every == validation_every / 2
  void Check() const;
};

// Runs of consecutive frame ids in `frames` (sorted ascending), as index ranges [begin, end).
std::vector<std::pair<size_t, size_t>> ConsecutiveRuns(const std::vector<long>& frames);

// True for samples (frame ids from a recording of `total_frames` frames, in order) that are
// held out for validation.
std::vector<bool> ValidationMask(const std::vector<long>& frames, long first_frame, long total_frames,
                                 const SplitOptions& options);

}  // namespace slowmark
