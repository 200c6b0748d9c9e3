#include "localize/zones/dictionary.h"

#include <gtest/gtest.h>

namespace slowmark::zones {
namespace {

TEST(Dictionary, GrowsOnlyAboveItsThreshold) {
  Dictionary d(2, Metric::kL2, 1.0);
  const float a[] = {0, 0}, near[] = {0.5f, 0.25f}, far[] = {1.2f, 0}, exact[] = {0, 1};
  bool added = false;
  EXPECT_EQ(d.FindOrAdd(a, &added), 0);
  EXPECT_TRUE(added);
  EXPECT_EQ(d.FindOrAdd(near, &added), 0);  // within the threshold: recognized
  EXPECT_FALSE(added);
  EXPECT_EQ(d.FindOrAdd(exact, &added), 0);  // exactly at the threshold: recognized
  EXPECT_FALSE(added);
  EXPECT_EQ(d.size(), 1);
  EXPECT_EQ(d.FindOrAdd(far, &added), 1);  // 1.2 > 1.0: a new word
  EXPECT_TRUE(added);
  EXPECT_EQ(d.size(), 2);
  EXPECT_EQ(d.Find(far), 1);
}

TEST(Dictionary, ChiSquareThresholdIsInChiSquareUnits) {
  Dictionary d(2, Metric::kChiSquare, 0.1);
  const float a[] = {0.5f, 0.5f}, b[] = {0.3f, 0.7f}, c[] = {0.2f, 0.8f};
  // χ²(a, b) = 0.04/0.8 + 0.04/1.2 = 0.0833 <= 0.1; χ²(a, c) = 0.09/0.7 + 0.09/1.3 = 0.198 > 0.1
  d.FindOrAdd(a);
  EXPECT_EQ(d.Find(b), 0);
  EXPECT_EQ(d.Find(c), -1);
}

TEST(Dictionary, WordsRememberTheZonesTheyWereSeenIn) {
  Dictionary d(1, Metric::kL2, 0.5);
  const float a[] = {0};
  const int w = d.FindOrAdd(a);
  EXPECT_EQ(d.ZoneCount(w), 0);
  d.MarkSeen(w, 3);
  d.MarkSeen(w, 3);
  d.MarkSeen(w, 200);
  EXPECT_EQ(d.ZoneCount(w), 2);
  EXPECT_TRUE(d.SeenIn(w, 3));
  EXPECT_TRUE(d.SeenIn(w, 200));
  EXPECT_FALSE(d.SeenIn(w, 0));
}

}  // namespace
}  // namespace slowmark::zones
