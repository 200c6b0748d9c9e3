// The reduced pipeline end to end (issue 5, "Tests"): the README's main job on a smaller
// input — a 720 x 120 small garden, a 600-frame random mapping run with anchors and a
// 300-frame random test run (a second mowing session, another seed) without them — through
// anchors, define, label, detector training, map (with the binary-code prior), localize,
// evaluate and report. The bound is loose but fails when localization is broken: the fused
// landmark median, without and with the prior, must beat always answering the mapped area's
// centre and stay under a quarter of the garden's diagonal, and most test frames must see a
// landmark. (On the 0.5 m test grid, which also visits places so short a mapping run never
// went, the landmarks alone are not better than the centre at this size: README, status.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/progress.h"
#include "core/recording.h"
#include "localize/evaluation.h"
#include "tests/core/test_dir.h"
#include "tools/demo_pipeline.h"

namespace slowmark {
namespace {

class DemoPipelineTest : public testing::TempDirTest {};

constexpr int kMappingFrames = 600;

// Median error of always answering the centre of the mapping run's bounding box.
double CentreMedian(const Recording& mapping, const Recording& test) {
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const auto& f : mapping.frames) {
    min_x = std::min(min_x, f.truth->x), max_x = std::max(max_x, f.truth->x);
    min_y = std::min(min_y, f.truth->y), max_y = std::max(max_y, f.truth->y);
  }
  std::vector<double> d;
  for (const auto& f : test.frames) d.push_back(std::hypot(f.truth->x - (min_x + max_x) / 2, f.truth->y - (min_y + max_y) / 2));
  return Percentile(d, 0.5);
}

TEST_F(DemoPipelineTest, ReducedPipelineLocalizesBetterThanTheCentre) {
  DefaultProgressOptions().quiet = true;
  DemoOptions o;
  o.scene = "small";
  o.mapping_frames = kMappingFrames;
  o.width = 720;
  o.test_trajectory = "random";
  o.test_frames = 300;
  o.fourier_baseline = false;
  const DemoResult r = RunDemo(o, root_ / "demo");
  const Recording mapping = ReadRecording(root_ / "demo" / "mapping");
  const Recording test = ReadRecording(root_ / "demo" / "test");
  const EstimatorMetrics* alone = r.metrics.Find("fused");
  const EstimatorMetrics* fused = r.metrics_prior.Find("fused");
  ASSERT_NE(alone, nullptr) << r.table;
  ASSERT_NE(fused, nullptr) << r.table_prior;
  const double centre = CentreMedian(mapping, test);
  const double diagonal = std::hypot(11.0, 8.0);  // the small garden's lawn, m
  std::printf("landmarks alone:\n%s\nwith the prior:\n%s\nalways the centre: %.2f m\n", r.table.c_str(),
              r.table_prior.c_str(), centre);
  EXPECT_LT(alone->median, 0.25 * diagonal);
  EXPECT_LT(alone->median, centre);
  EXPECT_GT(r.metrics.coverage, 0.8);  // frames with at least one landmark detected
  EXPECT_LT(fused->median, 0.25 * diagonal);
  EXPECT_LT(fused->median, centre);
  EXPECT_GT(r.metrics_prior.coverage, 0.9);
  EXPECT_TRUE(std::filesystem::exists(r.report));
}

}  // namespace
}  // namespace slowmark
