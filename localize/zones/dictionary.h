// An incremental dictionary of visual words for one feature space (ICRA 2007 §IV-B):
//
//   a feature's word is its nearest word if that lies within the space's threshold, else the
//   feature starts a new word at its own position (fixed-radius, order-dependent clustering;
//   the paper's "incremental nearest neighbor classifier"); a word's statistics are the zones
//   it has been seen in (a set, not counts: the paper's words vote for every zone "in which
//   they have been perceived at least once").
//
// Thresholds are in the paper's units: the χ² value for histograms, the L2 distance for SIFT
// (unit-length descriptors). A feature exactly at the threshold is recognized (<=).
// The search is localize/zones/word_index.h's index: exact, or an approximate k-d forest.
#pragma once

#include <cstdint>
#include <vector>

#include "localize/zones/word_index.h"

namespace slowmark::zones {

// At most this many zones per model: a word's zone set is a fixed-size bit set.
inline constexpr int kMaxZones = 256;
inline constexpr int kZoneBlocks = kMaxZones / 64;

class Dictionary {
 public:
  // threshold: > 0, in the paper's units for `metric` (see above); search: exact or a forest
  // (word_index.h).
  Dictionary(int dims, Metric metric, double threshold, const WordSearchOptions& search = {});

  int dims() const { return index_.dims(); }
  Metric metric() const { return index_.metric(); }
  double threshold() const { return threshold_; }
  int size() const { return index_.size(); }
  const WordIndex& index() const { return index_; }

  // The feature's word (within the threshold), or -1: an unknown feature. No allocation.
  int Find(const float* feature) const;
  // Learning: the feature's word, added as a new word when there is none; *added says which.
  int FindOrAdd(const float* feature, bool* added = nullptr);
  // Words restored from a model file in id order (n x dims values and their zone sets,
  // kZoneBlocks per word); one tree is built over them.
  void Restore(const std::vector<float>& words, const std::vector<std::uint64_t>& zone_sets);

  // Records that `word` was seen in `zone` (0 <= zone < kMaxZones).
  void MarkSeen(int word, int zone);
  bool SeenIn(int word, int zone) const {
    return (zone_sets_[size_t(word) * kZoneBlocks + size_t(zone / 64)] >> (zone % 64)) & 1u;
  }
  // In how many zones `word` has been seen.
  int ZoneCount(int word) const { return zone_counts_[size_t(word)]; }
  // The zone bit sets, kZoneBlocks per word, in id order (for the model file).
  const std::vector<std::uint64_t>& zone_sets() const { return zone_sets_; }

 private:
  WordIndex index_;
  double threshold_;
  float radius_;  // the threshold as a metric radius (distance.h MetricRadius)
  std::vector<std::uint64_t> zone_sets_;
  std::vector<std::uint16_t> zone_counts_;
};

}  // namespace slowmark::zones
