// ParallelFor: run independent tasks on a few threads, with no global state (docs/design.md §1:
// every result is a function of its inputs and a seed).
//
// Why: the layers parallelize over fixed pieces of work (frames, tracks, receptive fields, sample
// stripes). The partition never depends on the thread count, so results are bit-identical for
// any number of threads; only the schedule changes. Each task must write only its own output
// slot.
//
// Contract: task(i) is called exactly once for each i in [0, count) unless a task throws. Tasks
// are claimed in order from a shared counter by min(threads, count) threads, the calling thread
// among them (threads <= 0: all hardware threads). After the first exception no new task is
// claimed, and that exception is rethrown here once every thread has joined.
#pragma once

#include <functional>

namespace slowmark {

// Number of hardware threads (>= 1).
int HardwareThreads();

// Calls task(i) for i in [0, count) as described above; count <= 0 does nothing.
void ParallelFor(int count, int threads, const std::function<void(int)>& task);

}  // namespace slowmark
