#include "tools/simgarden/scene.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark::sim {
namespace {

TEST(Scene, DefaultOptionsPassCheck) { EXPECT_NO_THROW(SceneOptions().Check()); }

TEST(Scene, UnknownNameIsRejected) {
  SceneOptions o;
  o.name = "jungle";
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(Scene, AreasMatchTheNamedGardens) {
  for (const auto& [name, area] : std::vector<std::pair<std::string, double>>{{"small", 88}, {"sim18", 324}, {"big", 494}}) {
    SceneOptions o;
    o.name = name;
    const Scene s = BuildScene(o);
    EXPECT_NEAR(s.LawnArea(), area, 0.02 * area) << name;
    EXPECT_EQ(s.tags.size(), 3u) << name;
    EXPECT_EQ(s.landmarks.size(), 3u) << name;
    EXPECT_FALSE(s.zones.empty()) << name;
  }
}

// Issue 27: big has at least 5 named zones, sim18 at least 4; every free lawn point is in one.
TEST(Scene, ZonesAsAnOwnerWouldNameThem) {
  for (const auto& [name, at_least] : std::vector<std::pair<std::string, size_t>>{{"sim18", 4}, {"big", 5}}) {
    SceneOptions o;
    o.name = name;
    const Scene s = BuildScene(o);
    EXPECT_GE(s.zones.size(), at_least) << name;
    for (double x = s.extent_min.x(); x < s.extent_max.x(); x += 0.5)
      for (double y = s.extent_min.y(); y < s.extent_max.y(); y += 0.5)
        if (s.IsFree({x, y}, 0.3)) {
          EXPECT_NE(s.ZoneAt({x, y}), "") << name << " at " << x << ", " << y;
        }
  }
}

TEST(Scene, AnchorsOffRemovesTheTagsButKeepsLandmarks) {
  SceneOptions o;
  o.anchors = false;
  const Scene s = BuildScene(o);
  EXPECT_TRUE(s.tags.empty());
  EXPECT_EQ(s.landmarks.size(), 3u);
}

TEST(Scene, TagsSitNextToTheirLandmarkOnTheSameSurface) {
  const Scene s = BuildScene(SceneOptions());
  for (const TagBoard& t : s.tags) {
    const LandmarkRegion* lm = nullptr;
    for (const auto& l : s.landmarks)
      if (l.tag_id == t.id) lm = &l;
    ASSERT_NE(lm, nullptr);
    EXPECT_GT(t.normal.dot(lm->normal), 0.999);                      // same orientation
    EXPECT_LT(std::abs((t.center - lm->center).dot(t.normal)), 0.01);  // same plane
    EXPECT_LT((t.center - lm->center).norm(), 2.0);                   // next to each other
    EXPECT_GE(t.paper_width, 0.29);
    EXPECT_LE(t.paper_width, 0.6);
  }
}

}  // namespace
}  // namespace slowmark::sim
