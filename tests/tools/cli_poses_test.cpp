// `slowmark poses`: help, a clear line when COLMAP is missing, and `poses compare`.
#include <gtest/gtest.h>

#include "tests/core/sample_recording.h"
#include "tests/tools/cli_run.h"

namespace slowmark::testing {
namespace {

class CliPosesTest : public TempDirTest {};

TEST_F(CliPosesTest, HelpNamesTheAlignmentsAndUnits) {
  const CliResult r = RunSlowmark("poses colmap --help", root_);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"odometry", "truth", "tags", "none", "--tag-size", ", m", "--model"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

TEST_F(CliPosesTest, MissingColmapIsOneLineThatSaysWhatToInstall) {
  WriteSampleRecording(root_ / "rec");
  const CliResult r = RunSlowmark("-q poses colmap --recording '" + (root_ / "rec").string() +
                                      "' --colmap /nonexistent/colmap --out '" +
                                      (root_ / "out").string() + "'",
                                  root_);
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("install COLMAP"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(root_ / "out"));
}

TEST_F(CliPosesTest, CompareAlignsAScaledTrajectory) {
  // The estimate is the reference scaled by 2, rotated by 90 degrees and shifted.
  std::string reference = "# t x y z qx qy qz qw\n", estimate = reference;
  for (int i = 0; i < 6; ++i) {
    const double x = i, y = 0.5 * i * i, z = 0.1 * i;
    reference += std::to_string(i) + " " + std::to_string(x) + " " + std::to_string(y) + " " +
                 std::to_string(z) + " 0 0 0 1\n";
    estimate += std::to_string(i) + " " + std::to_string(-2 * y + 5) + " " +
                std::to_string(2 * x + 1) + " " + std::to_string(2 * z) + " 0 0 0 1\n";
  }
  WriteText(root_ / "ref.tum", reference);
  WriteText(root_ / "est.tum", estimate);
  const CliResult r = RunSlowmark("poses compare --estimate '" + (root_ / "est.tum").string() +
                                      "' --reference '" + (root_ / "ref.tum").string() + "'",
                                  root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 of 6 poses associated"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alignment scale 0.5\n"), std::string::npos) << r.out;
  const size_t max_at = r.out.find("max ");
  ASSERT_NE(max_at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(max_at + 4)), 1e-5) << r.out;  // m; inputs have 6 decimals
}

}  // namespace
}  // namespace slowmark::testing
