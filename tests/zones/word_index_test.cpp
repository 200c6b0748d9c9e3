#include "localize/zones/word_index.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace slowmark::zones {
namespace {

// Clustered random data (words around a few centres), like features of a few zones.
std::vector<float> RandomWords(std::mt19937* rng, int n, int dims, bool histogram) {
  std::normal_distribution<float> g(0, 1);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> centres(size_t(20 * dims));
  for (float& c : centres) c = histogram ? u(*rng) : g(*rng);
  std::vector<float> words(size_t(n) * size_t(dims));
  for (int i = 0; i < n; ++i) {
    const float* c = centres.data() + size_t((*rng)() % 20) * size_t(dims);
    float sum = 0;
    for (int d = 0; d < dims; ++d) {
      float v = c[d] + 0.15f * g(*rng);
      if (histogram) v = std::max(0.f, v);
      words[size_t(i) * size_t(dims) + size_t(d)] = v;
      sum += v;
    }
    if (histogram)
      for (int d = 0; d < dims; ++d) words[size_t(i) * size_t(dims) + size_t(d)] /= sum > 0 ? sum : 1;
  }
  return words;
}

void ExpectSameAsBruteForce(Metric metric, int dims, bool histogram, bool bulk) {
  std::mt19937 rng(11 + dims);
  const int n = 3000;
  const std::vector<float> words = RandomWords(&rng, n, dims, histogram);
  WordIndex index(dims, metric);
  if (bulk) {
    index.AddAll(words.data(), n);
  } else {
    for (int i = 0; i < n; ++i) EXPECT_EQ(index.Add(words.data() + size_t(i) * size_t(dims)), i);
  }
  const std::vector<float> queries = RandomWords(&rng, 500, dims, histogram);
  int found = 0;
  // Radii around the typical nearest-word distance, so that some queries find a word and some do not.
  const float typical = index.NearestLinear(queries.data(), 1e9f).distance;
  const std::vector<float> radii = {0.5f * typical, typical, 1.2f * typical, 1e9f};
  for (const float radius : radii) {
    for (int q = 0; q < 500; ++q) {
      const float* query = queries.data() + size_t(q) * size_t(dims);
      const NearestWord tree = index.Nearest(query, radius), brute = index.NearestLinear(query, radius);
      ASSERT_EQ(tree.id, brute.id) << "query " << q << " radius " << radius;
      EXPECT_EQ(tree.distance, brute.distance);
      found += tree.id >= 0;
    }
  }
  EXPECT_GT(found, 500);  // the radii matter: some queries find a word, some do not
  EXPECT_LT(found, 2000);
  EXPECT_GT(typical, 0.f);
}

TEST(WordIndex, NearestEqualsBruteForceL2Incremental) { ExpectSameAsBruteForce(Metric::kL2, 128, false, false); }
TEST(WordIndex, NearestEqualsBruteForceL2Bulk) { ExpectSameAsBruteForce(Metric::kL2, 128, false, true); }
TEST(WordIndex, NearestEqualsBruteForceChiSquareIncremental) {
  ExpectSameAsBruteForce(Metric::kChiSquare, 16, true, false);
}
TEST(WordIndex, NearestEqualsBruteForceChiSquareBulk) { ExpectSameAsBruteForce(Metric::kChiSquare, 16, true, true); }

TEST(WordIndex, KeepsLogarithmicallyManyTrees) {
  std::mt19937 rng(5);
  const std::vector<float> words = RandomWords(&rng, 5000, 16, true);
  WordIndex index(16, Metric::kChiSquare);
  for (int i = 0; i < 5000; ++i) {
    index.Add(words.data() + size_t(i) * 16);
    // At most one tree per bit of size / kBufferWords.
    int bits = 0;
    for (int m = index.size() / WordIndex::kBufferWords; m; m >>= 1) ++bits;
    ASSERT_LE(index.tree_count(), bits);
  }
  EXPECT_GE(index.tree_count(), 1);
}

TEST(WordIndex, EmptyAndOutOfRadius) {
  WordIndex index(2, Metric::kL2);
  const float q[] = {0, 0}, w[] = {3, 4};
  EXPECT_EQ(index.Nearest(q, 10).id, -1);
  index.Add(w);
  EXPECT_EQ(index.Nearest(q, 4.9f).id, -1);
  EXPECT_EQ(index.Nearest(q, 5.0f).id, 0);  // a word exactly at the radius is found
  EXPECT_FLOAT_EQ(index.Nearest(q, 5.0f).distance, 5.f);
}

}  // namespace
}  // namespace slowmark::zones
