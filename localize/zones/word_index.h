// The nearest-word index of a zone dictionary (ICRA 2007 §IV-B; the paper's linear search was
// its limit at about 7 rooms, §VI): exact nearest neighbour within a radius, with words added
// one at a time.
//
// Structure: vantage-point trees (Yianilos 1993) over the metric of localize/zones/distance.h
// (L2, or √χ²), kept by the logarithmic method (Bentley & Saxe 1980): new words go into a small
// buffer that is scanned linearly; when it holds kBufferWords words it becomes a tree, and trees
// of equal size are merged (rebuilt as one), so there are at most log2(n / kBufferWords) + 1
// trees and a word is rebuilt O(log n) times over its life (amortized O(log² n) per insertion).
// Each tree keeps its words in its own order, contiguously, so a leaf is one linear block.
//
// Search: Nearest(q, radius) visits the buffer, then every tree, with the bound τ starting at
// the radius and shrinking to the best distance found; a subtree is skipped only when the
// triangle inequality proves that none of its words is nearer than τ (with a relative slack
// of 1e-4 against float rounding, so pruning never loses the true answer). The result is
// therefore exact: the same word as NearestLinear, a brute-force scan (ties: the smaller id).
// Measured (docs/results/zones.md): for 16-bin histograms 7x (10^3 words) to 137x (10^6) faster
// than the scan; for SIFT's 128 dimensions it prunes little below 10^5 words (16x at 10^6).
//
// Approximate mode (WordSearchOptions::forest_trees > 0): the words are held in a forest of
// randomized k-d trees (OpenCV's FLANN, cvflann::KDTreeIndex, for L2 and χ² alike: the k-d
// tree needs only a per-coordinate lower bound, which χ² has) searched best-bin-first with at
// most `checks` leaf words examined per query, plus a buffer of the newest words scanned
// linearly; the forest is rebuilt over every word when the buffer holds kForestBuffer words or
// 1/kForestGrowth of the forest's, whichever is more (so the buffer stays short: a loaded
// model's search is mostly the forest's; a dictionary of n words is rebuilt about
// kForestGrowth · ln(n / (kForestBuffer · kForestGrowth)) + kForestGrowth times, each
// O(n log n)). AddAll builds the forest and buffer that adding the words one by one would have
// left, so a model answers the same whether its index grew while learning or was built in one
// piece when loaded. The search starts with the radius as bound, so it answers a word
// within the radius or none; it may miss the true nearest word (recall < 1, measured against
// NearestLinear in docs/results/zones.md and bounded from below in tests/zones/word_index_test.cpp),
// never answer a word beyond the radius. The trees are built from a fixed seed, so the same
// words give the same answers.
//
// Thread-safety: Nearest and NearestLinear are const; the exact mode allocates nothing (the
// recursion uses the stack), the forest a bit set per query; Add is not thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "localize/zones/distance.h"

namespace slowmark::zones {

struct NearestWord {
  int id = -1;          // -1: no word within the radius
  float distance = 0;   // metric distance (L2 or √χ²) to the word
};

struct WordSearchOptions {
  int forest_trees = 0;  // 0: exact search (vantage-point trees); 1..16: randomized k-d trees (approximate)
  int checks = 32;       // forest: leaf words examined per query at most (recall against cost), 1..1000000
  void Check() const;
};

class WordIndex {
 public:
  static constexpr int kBufferWords = 64;  // words scanned linearly before they become a tree
  static constexpr int kLeafWords = 8;     // a tree node of at most this many words is a leaf
  static constexpr int kForestBuffer = 256;  // forest: newest words scanned linearly before a rebuild, at least
  static constexpr int kForestGrowth = 32;   // ... or 1/kForestGrowth of the forest's words

  WordIndex(int dims, Metric metric, const WordSearchOptions& search = {});

  int dims() const { return dims_; }
  Metric metric() const { return metric_; }
  const WordSearchOptions& search() const { return search_; }
  int size() const { return int(ids_in_order_); }
  // The word `id` (0 <= id < size()), dims() values.
  const float* word(int id) const { return words_.data() + size_t(id) * size_t(dims_); }
  // All words in id order, size() x dims() values.
  const std::vector<float>& words() const { return words_; }

  // Adds a word (dims() values) and returns its id (ids are 0, 1, 2, ... in order of addition).
  int Add(const float* values);
  // Adds many words at once (n x dims() values) to an index that holds none: exact mode, one
  // tree over everything (same answers as Add one by one); forest mode, the same forest and
  // buffer as Add one by one (the same answers).
  void AddAll(const float* values, int n);

  // The nearest word at metric distance <= radius, or id -1 (approximate in the forest mode:
  // then a word within the radius, usually the nearest, or -1).
  NearestWord Nearest(const float* query, float radius) const;
  // The same answer by a linear scan over every word (the reference; also the paper's method).
  NearestWord NearestLinear(const float* query, float radius) const;

  // Trees currently held (for tests of the logarithmic method).
  int tree_count() const { return int(trees_.size()); }

 private:
  struct Tree {
    int first_id = 0, count = 0;        // the contiguous id range it holds
    std::vector<float> points;          // count x dims, in tree order
    std::vector<int> ids;               // tree order -> word id
    std::vector<float> mu;              // per node (indexed by its vantage position): median distance
    std::vector<float> reach;           // per node: largest distance from the vantage to its subtree
    std::vector<int> split;             // per node: first position of the outer part
  };
  struct Best {
    float squared;  // best squared distance so far (τ² while nothing is found)
    float tau;      // metric bound
    int id;
  };

  void Rebuild(Tree* tree) const;
  void BuildNode(Tree* tree, int lo, int hi, std::vector<float>* scratch, std::uint64_t* rng) const;
  void SearchNode(const Tree& tree, int lo, int hi, const float* query, Best* best) const;
  void Offer(const float* point, int id, const float* query, Best* best) const;
  void MergeTrees();
  struct Forest;
  void RebuildForest(int count);  // over words 0 .. count-1; the buffer starts at count
  // How many words the forest holds after n words were added one by one (the rebuild rule).
  static int ForestSize(int n);
  void ForestSearch(const float* query, Best* best) const;

  int dims_;
  Metric metric_;
  WordSearchOptions search_;
  std::shared_ptr<const Forest> forest_;  // forest mode: the words before buffer_first_ (immutable, shared by copies)
  long ids_in_order_ = 0;
  std::vector<float> words_;  // every word, in id order
  std::vector<Tree> trees_;   // oldest (largest) first; the buffer is the ids after the last tree
  int buffer_first_ = 0;      // first id of the buffer
};

}  // namespace slowmark::zones
