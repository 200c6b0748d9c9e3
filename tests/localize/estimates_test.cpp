#include "localize/estimates.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class EstimatesTest : public testing::TempDirTest {};

TEST_F(EstimatesTest, RoundTrip) {
  const std::vector<Estimate> rows = {{0, "landmark/2", 1.25, -3.5, 2.5}, {0, "fused", 1.0, 2.0, 1}, {3, "fourier-sfa", 4, 5, 0.5}};
  WriteEstimates(root_ / "e.csv", rows);
  const auto back = ReadEstimates(root_ / "e.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].estimator, "landmark/2");
  EXPECT_DOUBLE_EQ(back[0].x, 1.25);
  EXPECT_DOUBLE_EQ(back[2].weight, 0.5);
  EXPECT_EQ(back[2].frame, 3);
}

TEST_F(EstimatesTest, BadInputNamesFileLineAndField) {
  testing::WriteText(root_ / "e.csv", "frame,estimator,x,y,weight\n0,fused,1,2,1\n1,landmark/x,1,2,1\n");
  try {
    ReadEstimates(root_ / "e.csv");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("e.csv:3: field 'estimator'"), std::string::npos) << e.what();
  }
  testing::WriteText(root_ / "f.csv", "frame,estimator,x,y,weight\n0,fused,abc,2,1\n");
  try {
    ReadEstimates(root_ / "f.csv");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.csv:2: field 'x'"), std::string::npos) << e.what();
  }
  testing::WriteText(root_ / "g.csv", "frame,estimator,x,y\n0,fused,1,2\n");
  EXPECT_THROW(ReadEstimates(root_ / "g.csv"), Error);
}

}  // namespace
}  // namespace slowmark
