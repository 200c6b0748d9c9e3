// slowmark evaluate --scaling and report --scaling on a tiny recording (issue 5, item 5): the
// scaling.json a user gets, the plot, and a clear error on bad estimates.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/core/sample_recording.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::RunSlowmark;
using testing::WriteText;

class CliEvaluateTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_TRUE(fs::exists(testing::SlowmarkBinary())) << testing::SlowmarkBinary();
    rec_ = root_ / "rec";
    frames_ = testing::WriteSampleRecording(rec_);
  }
  // Landmark 4 is 1 m below the truth, landmark 9 is 1 m above: fused, they are exact.
  void WriteBiasedEstimates(const fs::path& file) {
    std::string csv = "frame,estimator,x,y,weight\n";
    for (const FrameRecord& f : frames_) {
      const std::string frame = std::to_string(f.frame), x = std::to_string(f.truth->x);
      csv += frame + ",landmark/4," + x + "," + std::to_string(f.truth->y - 1) + ",1\n";
      csv += frame + ",landmark/9," + x + "," + std::to_string(f.truth->y + 1) + ",1\n";
    }
    WriteText(file, csv);
  }
  fs::path rec_;
  std::vector<FrameRecord> frames_;
};

TEST_F(CliEvaluateTest, ScalingJsonAndPlot) {
  WriteBiasedEstimates(root_ / "est.csv");
  const std::string args = "--recording '" + rec_.string() + "' --estimates '" + (root_ / "est.csv").string() + "'";
  testing::CliResult r = RunSlowmark("-q evaluate " + args + " --scaling '" + (root_ / "scaling.json").string() +
                                         "' --permutations 8 --out '" + (root_ / "metrics.json").string() + "'",
                                     root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(root_ / "scaling.json"));
  EXPECT_EQ(j["permutations"], 8);
  EXPECT_EQ(j["landmarks"], nlohmann::json::array({4, 9}));
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_NEAR(j["points"][0]["median_m"].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(j["points"][1]["median_m"].get<double>(), 0.0, 1e-5);
  EXPECT_NE(r.out.find("| 2 | 0.00 m |"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(root_ / "metrics.json"));
  r = RunSlowmark("-q report " + args + " --scaling '" + (root_ / "scaling.json").string() + "' --out '" +
                      (root_ / "report").string() + "'",
                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(root_ / "report" / "scaling.png"), 1000u);
  EXPECT_NE(testing::ReadText(root_ / "report" / "report.md").find("scaling.png"), std::string::npos);
}

// Issue 26: a file of `localize --filter` (the yaw and sigma columns, `filtered` rows) is
// evaluated and reported like any other: its own figures and a Filtered column.
TEST_F(CliEvaluateTest, FilteredRowsAreEvaluatedAndReported) {
  std::string csv = "frame,estimator,x,y,weight,support,low_confidence,yaw,sigma\n";
  for (const FrameRecord& f : frames_) {
    const std::string frame = std::to_string(f.frame), x = std::to_string(f.truth->x);
    csv += frame + ",fused," + x + "," + std::to_string(f.truth->y + 1) + ",1,,0,,\n";
    csv += frame + ",filtered," + x + "," + std::to_string(f.truth->y + 0.25) + ",1,,0,0.5,0.2\n";
  }
  WriteText(root_ / "est.csv", csv);
  const std::string args = "--recording '" + rec_.string() + "' --estimates '" + (root_ / "est.csv").string() + "'";
  testing::CliResult r = RunSlowmark("-q evaluate " + args + " --out '" + (root_ / "metrics.json").string() + "'", root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(root_ / "metrics.json"));
  bool found = false;
  for (const nlohmann::json& e : j["estimators"])
    if (e["estimator"] == "filtered") {
      found = true;
      EXPECT_NEAR(e["median_m"].get<double>(), 0.25, 1e-5);
      EXPECT_NEAR(e["detection_rate"].get<double>(), 1.0, 1e-9);
    }
  EXPECT_TRUE(found) << j.dump();
  EXPECT_NE(r.out.find("Filtered"), std::string::npos) << r.out;
  r = RunSlowmark("-q report " + args + " --out '" + (root_ / "report").string() + "'", root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(root_ / "report" / "trajectory.png"), 1000u);
  EXPECT_NE(testing::ReadText(root_ / "report" / "report.md").find("filtered"), std::string::npos);
}

TEST_F(CliEvaluateTest, ScalingWithoutLandmarkRowsFailsAndWritesNothing) {
  WriteText(root_ / "est.csv", "frame,estimator,x,y,weight\n10,fourier-sfa,1,2,1\n");
  const testing::CliResult r =
      RunSlowmark("evaluate --recording '" + rec_.string() + "' --estimates '" + (root_ / "est.csv").string() +
                      "' --scaling '" + (root_ / "scaling.json").string() + "' --out '" +
                      (root_ / "metrics.json").string() + "'",
                  root_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("est.csv: no landmark/<id> rows"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root_ / "scaling.json"));
  EXPECT_FALSE(fs::exists(root_ / "metrics.json"));
}

}  // namespace
}  // namespace slowmark
