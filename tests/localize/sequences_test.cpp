#include "localize/sequences.h"
#include <algorithm>

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark {
namespace {

TEST(Sequences, ConsecutiveRunsSplitAtGaps) {
  const auto runs = ConsecutiveRuns({3, 4, 5, 9, 10, 20});
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0], (std::pair<size_t, size_t>{0, 3}));
  EXPECT_EQ(runs[1], (std::pair<size_t, size_t>{3, 5}));
  EXPECT_EQ(runs[2], (std::pair<size_t, size_t>{5, 6}));
}

TEST(Sequences, ValidationMaskHoldsOutInterleavedBlocksOfTheSamples) {
  // 10 blocks of 10 samples, every 5th from block 2: samples 20-29 and 70-79.
  const std::vector<bool> mask = ValidationMask(100, SplitOptions());
  ASSERT_EQ(mask.size(), 100u);
  for (size_t i = 0; i < 100; ++i)
    EXPECT_EQ(mask[i], (i >= 20 && i < 30) || (i >= 70 && i < 80)) << i;
}

TEST(Sequences, EveryStreamOfEnoughSamplesGetsHeldOutSamples) {
  // The blocks follow the samples, so a landmark seen on one stretch of the recording only (the
  // case that failed with blocks over the recording's frames) still has 20 % held out.
  for (size_t n : {10u, 37u, 50u, 333u}) {
    const std::vector<bool> mask = ValidationMask(n, SplitOptions());
    const long held = std::count(mask.begin(), mask.end(), true);
    EXPECT_GE(held, long(n / 5) - 1) << n;
    EXPECT_LE(held, long(n / 5) + 2) << n;
  }
  EXPECT_TRUE(ValidationMask(0, SplitOptions()).empty());
  SplitOptions bad;
  bad.validation_every = 1;
  EXPECT_THROW(ValidationMask(10, bad), UsageError);
}

}  // namespace
}  // namespace slowmark
