// ParallelFor for the anchors and landmarks layers: independent tasks on a few threads.
//
// Tasks are claimed in order from a shared counter; the first exception a task throws is
// rethrown after every thread has joined. Results must not depend on the schedule: each
// task writes only its own output slot.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace slowmark {

// Hardware threads (>= 1).
inline int AnchorsHardwareThreads() {
  return std::max(1, int(std::thread::hardware_concurrency()));
}

// Calls task(i) for i in [0, count) on min(threads, count) threads (threads <= 0: all
// hardware threads).
inline void ParallelTasks(int count, int threads, const std::function<void(int)>& task) {
  if (threads <= 0) threads = AnchorsHardwareThreads();
  threads = std::max(1, std::min(threads, count));
  if (threads <= 1) {
    for (int i = 0; i < count; ++i) task(i);
    return;
  }
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex mutex;
  auto worker = [&]() {
    for (int i = next++; i < count; i = next++) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace slowmark
