#include "core/memory_budget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace slowmark {
namespace {

// Restores the budget a test changed.
class MemoryBudgetTest : public ::testing::Test {
 protected:
  void TearDown() override { SetMemoryBudget(DefaultMemoryBudget()); }
};

TEST_F(MemoryBudgetTest, DefaultIsMostOfPhysicalMemory) {
  EXPECT_GT(DefaultMemoryBudget(), 1e8);
  EXPECT_EQ(MemoryBudget(), DefaultMemoryBudget());
}

TEST_F(MemoryBudgetTest, RefusesAboveTheBudgetWithTheEstimate) {
  SetMemoryBudget(2e9);
  EXPECT_NO_THROW(CheckMemory(2e9, "x", "y"));
  try {
    CheckMemory(3.5e9, "sfa fit (10 samples x 20000 dimensions)", "use fewer dimensions");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "sfa fit (10 samples x 20000 dimensions) needs about 3.5 GB, above the memory budget of 2 GB "
                 "(--max-memory); use fewer dimensions");
  }
}

TEST_F(MemoryBudgetTest, BadBudgetsAreUsageErrors) {
  for (double bad : {0.0, -1.0, std::nan(""), double(INFINITY)}) EXPECT_THROW(SetMemoryBudget(bad), UsageError) << bad;
}

}  // namespace
}  // namespace slowmark
