// ParallelFor: run independent tasks on a few threads, with no global state.
//
// Why: the SFA layer parallelizes over fixed "stripes" of work (receptive fields, sample
// blocks). The partition into stripes never depends on the thread count, so results are
// bit-identical for any number of threads; only the schedule changes.
#pragma once

#include <functional>

namespace slowmark::sfa {

// Number of hardware threads (>= 1).
int HardwareThreads();

// Calls task(i) for i in [0, count), on min(threads, count) threads (threads <= 0: all
// hardware threads). Tasks are claimed in order from a shared counter. The first exception
// thrown by a task is rethrown here after all threads have joined.
void ParallelFor(int count, int threads, const std::function<void(int)>& task);

}  // namespace slowmark::sfa
