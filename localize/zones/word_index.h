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
// Thread-safety: Nearest and NearestLinear are const and allocate nothing (the recursion uses
// the stack); Add is not thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "localize/zones/distance.h"

namespace slowmark::zones {

struct NearestWord {
  int id = -1;          // -1: no word within the radius
  float distance = 0;   // metric distance (L2 or √χ²) to the word
};

class WordIndex {
 public:
  static constexpr int kBufferWords = 64;  // words scanned linearly before they become a tree
  static constexpr int kLeafWords = 8;     // a tree node of at most this many words is a leaf

  WordIndex(int dims, Metric metric);

  int dims() const { return dims_; }
  Metric metric() const { return metric_; }
  int size() const { return int(ids_in_order_); }
  // The word `id` (0 <= id < size()), dims() values.
  const float* word(int id) const { return words_.data() + size_t(id) * size_t(dims_); }
  // All words in id order, size() x dims() values.
  const std::vector<float>& words() const { return words_; }

  // Adds a word (dims() values) and returns its id (ids are 0, 1, 2, ... in order of addition).
  int Add(const float* values);
  // Adds many words at once (n x dims() values) and builds one tree over everything: faster
  // than Add one by one, same search results.
  void AddAll(const float* values, int n);

  // The nearest word at metric distance <= radius, or id -1.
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

  int dims_;
  Metric metric_;
  long ids_in_order_ = 0;
  std::vector<float> words_;  // every word, in id order
  std::vector<Tree> trees_;   // oldest (largest) first; the buffer is the ids after the last tree
  int buffer_first_ = 0;      // first id of the buffer
};

}  // namespace slowmark::zones
