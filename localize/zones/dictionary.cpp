#include "localize/zones/dictionary.h"

#include <bitset>

#include "core/error.h"

namespace slowmark::zones {

Dictionary::Dictionary(int dims, Metric metric, double threshold, const WordSearchOptions& search)
    : index_(dims, metric, search), threshold_(threshold), radius_(float(MetricRadius(metric, threshold))) {
  SLOWMARK_CHECK(threshold > 0) << "dictionary threshold must be > 0";
}

int Dictionary::Find(const float* feature) const { return index_.Nearest(feature, radius_).id; }

int Dictionary::FindOrAdd(const float* feature, bool* added) {
  int word = Find(feature);
  if (added) *added = word < 0;
  if (word < 0) {
    word = index_.Add(feature);
    zone_sets_.resize(zone_sets_.size() + kZoneBlocks, 0);
    zone_counts_.push_back(0);
  }
  return word;
}

void Dictionary::Restore(const std::vector<float>& words, const std::vector<std::uint64_t>& zone_sets) {
  SLOWMARK_CHECK(size() == 0) << "Restore into a non-empty dictionary";
  const size_t n = words.size() / size_t(dims());
  SLOWMARK_CHECK(words.size() == n * size_t(dims()) && zone_sets.size() == n * kZoneBlocks)
      << "Restore: inconsistent sizes";
  index_.AddAll(words.data(), int(n));
  zone_sets_ = zone_sets;
  zone_counts_.assign(n, 0);
  for (size_t w = 0; w < n; ++w)
    for (int b = 0; b < kZoneBlocks; ++b)
      zone_counts_[w] = std::uint16_t(zone_counts_[w] + std::bitset<64>(zone_sets_[w * kZoneBlocks + size_t(b)]).count());
}

void Dictionary::MarkSeen(int word, int zone) {
  SLOWMARK_CHECK(word >= 0 && word < size() && zone >= 0 && zone < kMaxZones) << "MarkSeen out of range";
  std::uint64_t& block = zone_sets_[size_t(word) * kZoneBlocks + size_t(zone / 64)];
  const std::uint64_t bit = std::uint64_t(1) << (zone % 64);
  if (!(block & bit)) {
    block |= bit;
    ++zone_counts_[size_t(word)];
  }
}

}  // namespace slowmark::zones
