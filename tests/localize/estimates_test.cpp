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

// Issue 26: filtered rows carry yaw and sigma; the two columns appear only when a row has them,
// so files of runs without the filter keep the seven-column header older readers expect.
TEST_F(EstimatesTest, FilteredRowsRoundTripWithYawAndSigma) {
  Estimate filtered(4, "filtered", 1.5, 2.5, 1.0, std::nullopt, true);
  filtered.yaw = -0.75;
  filtered.sigma = 0.125;
  const std::vector<Estimate> rows = {{4, "fused", 1.0, 2.0, 1}, filtered};
  WriteEstimates(root_ / "e.csv", rows);
  EXPECT_EQ(EstimatesCsv(rows).substr(0, EstimatesCsv(rows).find('\n')),
            "frame,estimator,x,y,weight,support,low_confidence,yaw,sigma");
  const auto back = ReadEstimates(root_ / "e.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_FALSE(back[0].yaw);
  EXPECT_FALSE(back[0].sigma);
  EXPECT_EQ(back[1].estimator, "filtered");
  ASSERT_TRUE(back[1].yaw && back[1].sigma);
  EXPECT_DOUBLE_EQ(*back[1].yaw, -0.75);
  EXPECT_DOUBLE_EQ(*back[1].sigma, 0.125);
  EXPECT_TRUE(back[1].low_confidence);
  const std::vector<Estimate> plain = {{4, "fused", 1.0, 2.0, 1}};
  EXPECT_EQ(EstimatesCsv(plain).substr(0, EstimatesCsv(plain).find('\n')), "frame,estimator,x,y,weight,support,low_confidence");
}

// A landmark row's expected error (issue 22, localize/support.h) has a column of its own, after
// yaw and sigma; a file of an older run, with nine or seven columns, is still read.
TEST_F(EstimatesTest, ExpectedErrorRoundTripsAndNineColumnFilesAreRead) {
  Estimate landmark(2, "landmark/1", 1.5, 2.5, 4.0, 0.8, false);
  landmark.expected_error_m = 0.3125;
  const std::vector<Estimate> rows = {{2, "fused", 1.0, 2.0, 1}, landmark};
  const std::string text = EstimatesCsv(rows);
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,estimator,x,y,weight,support,low_confidence,yaw,sigma,expected_error");
  WriteEstimates(root_ / "e.csv", rows);
  const auto back = ReadEstimates(root_ / "e.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_FALSE(back[0].expected_error_m);
  ASSERT_TRUE(back[1].expected_error_m);
  EXPECT_DOUBLE_EQ(*back[1].expected_error_m, 0.3125);
  EXPECT_FALSE(back[1].yaw);
  testing::WriteText(root_ / "nine.csv",
                     "frame,estimator,x,y,weight,support,low_confidence,yaw,sigma\n0,filtered,1,2,1,,0,0.5,0.25\n");
  const auto nine = ReadEstimates(root_ / "nine.csv");
  ASSERT_EQ(nine.size(), 1u);
  EXPECT_FALSE(nine[0].expected_error_m);
  EXPECT_DOUBLE_EQ(*nine[0].sigma, 0.25);
  testing::WriteText(root_ / "bad.csv", "frame,estimator,x,y,weight,support,low_confidence,yaw,sigma,expected_error\n"
                                        "0,landmark/1,1,2,1,1,0,,,-0.5\n");
  try {
    ReadEstimates(root_ / "bad.csv");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2: field 'expected_error'"), std::string::npos) << e.what();
  }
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

// Issue 24 §4: duplicate rows, out-of-range positions and ids the scaling experiment could not
// parse are refused with file, line and field.
TEST_F(EstimatesTest, DuplicatesAndRangesAreRefused) {
  const auto error_of = [&](const std::string& rows) -> std::string {
    testing::WriteText(root_ / "e.csv", "frame,estimator,x,y,weight\n" + rows);
    try {
      ReadEstimates(root_ / "e.csv");
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of("0,fused,1,2,1\n0,landmark/1,1,2,1\n0,fused,1,2,1\n")
                .find("e.csv:4: field 'estimator': duplicate estimate: frame 0 already has a 'fused' row on line 2"),
            std::string::npos);
  EXPECT_NE(error_of("0,fused,1e308,2,1\n").find("e.csv:2: field 'x': out of range"), std::string::npos);
  EXPECT_NE(error_of("0,landmark/99999999999,1,2,1\n").find("e.csv:2: field 'estimator': unknown estimator"),
            std::string::npos);
  EXPECT_NE(error_of("-1,fused,1,2,1\n").find("e.csv:2: field 'frame'"), std::string::npos);
  EXPECT_NE(error_of("0,fused,1,2,0x10\n").find("e.csv:2: field 'weight': not a decimal number"), std::string::npos);
  EXPECT_EQ(error_of("0,fused,1,2,1\n0,landmark/1,1,2,1\n1,fused,1,2,1\n"), "no error");
  EXPECT_THROW(CheckUniqueEstimates({{0, "fused", 0, 0, 1}, {0, "fused", 1, 1, 1}}, "x"), Error);
}

}  // namespace
}  // namespace slowmark
