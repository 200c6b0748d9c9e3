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

// Queries as a dictionary sees them: half are a word seen again (the word plus noise of about
// a third of the radius, as the same feature in another image), half are new features (fresh
// random points of the same clusters).
std::vector<float> DictionaryQueries(std::mt19937* rng, const std::vector<float>& words, int n, int dims, bool histogram,
                                     float noise) {
  std::vector<float> queries = RandomWords(rng, n, dims, histogram);
  std::normal_distribution<float> g(0, noise / std::sqrt(float(dims)));
  const size_t count = words.size() / size_t(dims);
  for (int q = 0; q < n; q += 2) {
    const float* w = words.data() + (size_t((*rng)()) % count) * size_t(dims);
    for (int d = 0; d < dims; ++d)
      queries[size_t(q) * size_t(dims) + size_t(d)] = histogram ? std::max(0.f, w[d] + 0.5f * g(*rng) * w[d]) : w[d] + g(*rng);
  }
  return queries;
}

// The forest (approximate): never a word beyond the radius, never a word nearer than the exact
// answer's, and a seen-again feature finds the exact word nearly always; built one by one or in
// one piece, the same answers (the same forest and buffer, from a fixed seed).
void ExpectForestRecall(Metric metric, int dims, bool histogram, bool bulk, double min_recall) {
  std::mt19937 rng(21 + dims);
  const int n = 5000;
  const std::vector<float> words = RandomWords(&rng, n, dims, histogram);
  const WordSearchOptions search{4, 32};
  WordIndex forest(dims, metric, search), again(dims, metric, search), exact(dims, metric);
  exact.AddAll(words.data(), n);
  // `again` is built the other way (one by one against in one piece): the same answers.
  WordIndex& one_by_one = bulk ? again : forest;
  WordIndex& in_one_piece = bulk ? forest : again;
  in_one_piece.AddAll(words.data(), n);
  for (int i = 0; i < n; ++i) ASSERT_EQ(one_by_one.Add(words.data() + size_t(i) * size_t(dims)), i);
  // The radius: a fifth of the typical distance between words of one cluster.
  const float radius = 0.2f * exact.NearestLinear(RandomWords(&rng, 1, dims, histogram).data(), 1e9f).distance;
  const std::vector<float> queries = DictionaryQueries(&rng, words, 1000, dims, histogram, radius / 3);
  int with_word = 0, same = 0, found = 0;
  for (int q = 0; q < 1000; ++q) {
    const float* query = queries.data() + size_t(q) * size_t(dims);
    const NearestWord f = forest.Nearest(query, radius), e = exact.NearestLinear(query, radius);
    ASSERT_EQ(f.id, again.Nearest(query, radius).id) << "query " << q;
    if (f.id >= 0) {
      ++found;
      ASSERT_LE(f.distance, radius);
      ASSERT_GE(e.id, 0);  // the forest found a word within the radius, so the scan does
      ASSERT_GE(f.distance, e.distance);
      EXPECT_FLOAT_EQ(f.distance, MetricDistance(metric, query, words.data() + size_t(f.id) * size_t(dims), dims));
    }
    if (e.id >= 0) {
      ++with_word;
      same += f.id == e.id;
    }
  }
  EXPECT_GT(with_word, 300);  // the seen-again half, about
  EXPECT_LT(with_word, 900);  // the new features mostly have no word
  EXPECT_GE(double(same) / with_word, min_recall) << same << " of " << with_word;
  EXPECT_GE(found, same);
}

TEST(WordIndex, ForestRecallL2Bulk) { ExpectForestRecall(Metric::kL2, 128, false, true, 0.95); }
TEST(WordIndex, ForestRecallL2Incremental) { ExpectForestRecall(Metric::kL2, 128, false, false, 0.95); }
TEST(WordIndex, ForestRecallChiSquareBulk) { ExpectForestRecall(Metric::kChiSquare, 16, true, true, 0.95); }
TEST(WordIndex, ForestRecallChiSquareIncremental) { ExpectForestRecall(Metric::kChiSquare, 16, true, false, 0.95); }

TEST(WordIndex, ForestEmptyAndOutOfRadius) {
  WordIndex index(2, Metric::kL2, WordSearchOptions{4, 32});
  const float q[] = {0, 0}, w[] = {3, 4};
  EXPECT_EQ(index.Nearest(q, 10).id, -1);
  // Enough words for a forest (not only the linear buffer), all beyond the radius but one.
  for (int i = 0; i < 3 * WordIndex::kForestBuffer; ++i) {
    const float far[] = {100.f + float(i), 50.f};
    index.Add(far);
  }
  EXPECT_EQ(index.Nearest(q, 4.9f).id, -1);
  const int id = index.Add(w);
  EXPECT_EQ(index.Nearest(q, 4.9f).id, -1);
  EXPECT_EQ(index.Nearest(q, 5.0f).id, id);
  std::vector<float> all(index.words());
  WordIndex bulk(2, Metric::kL2, WordSearchOptions{4, 32});
  bulk.AddAll(all.data(), index.size());
  EXPECT_EQ(bulk.Nearest(q, 5.0f).id, id);  // in the forest itself, not the buffer
  EXPECT_EQ(bulk.Nearest(q, 4.9f).id, -1);
}

}  // namespace
}  // namespace slowmark::zones
