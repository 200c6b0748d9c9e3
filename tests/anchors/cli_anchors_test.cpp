// `slowmark anchors` end to end on a small simulated recording, and its errors.
#include <gtest/gtest.h>

#include "anchors/anchors_csv.h"
#include "tests/anchors/sim_recording.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

using testing::RunSlowmark;

class CliAnchorsTest : public testing::TempDirTest {};

TEST_F(CliAnchorsTest, WritesDetectorAndTrackerRows) {
  const auto dir = testing::SimRecording(testing::SmallSimOptions("random", 40, true));
  const auto r = RunSlowmark("-q anchors --recording '" + dir.string() + "' --out '" + (root_ / "a.csv").string() +
                                 "' --threads 2",
                             root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<AnchorRow> rows = ReadAnchors(root_ / "a.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_NE(r.out.find("from the detector"), std::string::npos) << r.out;
  const auto nt = RunSlowmark("-q anchors --no-track --recording '" + dir.string() + "' --out '" +
                                  (root_ / "b.csv").string() + "'",
                              root_);
  ASSERT_EQ(nt.exit_code, 0) << nt.err;
  const std::vector<AnchorRow> detector_only = ReadAnchors(root_ / "b.csv");
  for (const AnchorRow& a : detector_only) EXPECT_EQ(a.source, AnchorSource::kDetector);
  EXPECT_LE(detector_only.size(), rows.size());
}

TEST_F(CliAnchorsTest, BadInputIsOneLineAndNonZero) {
  const auto missing = RunSlowmark("anchors --recording '" + (root_ / "nope").string() + "' --out x.csv", root_);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.ErrLines().size(), 1u) << missing.err;
  const auto family = RunSlowmark("anchors --recording r --out x.csv --family tag99", root_);
  EXPECT_EQ(family.exit_code, 2);
  const auto help = RunSlowmark("anchors --help", root_);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--no-track"), std::string::npos);
  EXPECT_NE(help.out.find("--max-hamming"), std::string::npos);
  EXPECT_NE(help.out.find("--no-refine-edges"), std::string::npos);
  const auto hamming = RunSlowmark("anchors --recording r --out x.csv --max-hamming 3", root_);
  EXPECT_EQ(hamming.exit_code, 2);
}

// --max-hamming and --no-refine-edges reach the detector: the run succeeds and the rows are
// the detector's.
TEST_F(CliAnchorsTest, DetectorOptions) {
  const auto dir = testing::SimRecording(testing::SmallSimOptions("random", 40, true));
  const auto r = RunSlowmark("-q anchors --no-track --max-hamming 0 --no-refine-edges --recording '" + dir.string() +
                                 "' --out '" + (root_ / "a.csv").string() + "'",
                             root_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<AnchorRow> rows = ReadAnchors(root_ / "a.csv");
  ASSERT_FALSE(rows.empty());
  for (const AnchorRow& a : rows) EXPECT_EQ(a.source, AnchorSource::kDetector);
}

}  // namespace
}  // namespace slowmark
