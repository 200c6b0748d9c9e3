#include "core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace slowmark {
namespace {

TEST(ParallelFor, CallsEveryTaskOnceForAnyThreadCount) {
  for (int threads : {0, 1, 2, 7, 100}) {
    std::vector<int> calls(37, 0);
    ParallelFor(int(calls.size()), threads, [&](int i) { ++calls[size_t(i)]; });
    for (int c : calls) EXPECT_EQ(c, 1) << threads << " threads";
  }
}

TEST(ParallelFor, ZeroOrNegativeCountsCallNothing) {
  std::atomic<int> calls{0};
  ParallelFor(0, 4, [&](int) { ++calls; });
  ParallelFor(-3, 4, [&](int) { ++calls; });
  EXPECT_EQ(calls.load(), 0);
}

TEST(ParallelFor, RethrowsTheFirstExceptionAfterJoining) {
  for (int threads : {1, 3}) {
    std::atomic<int> running{0};
    EXPECT_THROW(ParallelFor(50, threads,
                             [&](int i) {
                               ++running;
                               if (i == 5) throw std::runtime_error("task 5");
                               --running;
                             }),
                 std::runtime_error);
    EXPECT_EQ(running.load(), 1);  // every other task finished before the rethrow
  }
}

TEST(ParallelFor, HardwareThreadsIsPositive) { EXPECT_GE(HardwareThreads(), 1); }

}  // namespace
}  // namespace slowmark
