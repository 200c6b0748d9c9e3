// The code index (ICRA 2010 §II-B, eq. (6)): a hash table addressed by the code itself,
//   a = Σ_i c^i 2^(i−1) mod S,
// searched in a Hamming ball of radius r by visiting the addresses of the query XOR every flip
// mask of weight ≤ r (a precomputed table, FlipMaskTable), plus the two alternatives the paper
// compares against: a linear popcount scan over all codes, and iterative sampling (draw random
// landmark ids until enough similar ones are found; its time depends on the number of hits
// wanted and their density, not on the map's size).
//
// Storage: S is given in bytes (CodeIndexOptions::table_bytes) and holds S / 4 bins, each the
// 32-bit head of a chain; every inserted landmark costs 16 bytes (code, id, next). Insertion is
// incremental (§II-B: useful for incremental map learning). Because S / 4 may be smaller than
// 2^K, a bin holds codes of several addresses; Lookup() compares the stored code with the
// expected one, so it returns exactly the ids whose code is within Hamming distance r of the
// query, each once, nearest first (ascending distance; insertion order within a distance).
#pragma once

#include <vector>

#include "localize/binary/binary_code.h"
#include "localize/binary/fast_random.h"

namespace slowmark::binary {

// Every K-bit mask of weight 0..max_radius, sorted by weight.
class FlipMaskTable {
 public:
  FlipMaskTable(int bits, int max_radius);
  int bits() const { return bits_; }
  int max_radius() const { return max_radius_; }
  // Masks of weight <= radius are masks()[0 .. CountUpTo(radius)).
  size_t CountUpTo(int radius) const { return ends_[size_t(radius)]; }
  const std::vector<Code>& masks() const { return masks_; }

 private:
  int bits_, max_radius_;
  std::vector<Code> masks_;
  std::vector<size_t> ends_;  // ends_[w] = number of masks of weight <= w
};

struct CodeIndexOptions {
  int bits = 32;                    // K, code length
  long table_bytes = 8L << 20;      // S in bytes (8 MB as in the paper), 4 bytes per bin
  void Check() const;
};

class CodeIndex {
 public:
  explicit CodeIndex(const CodeIndexOptions& options = {});
  const CodeIndexOptions& options() const { return options_; }
  long bins() const { return long(head_.size()); }
  size_t size() const { return codes_.size(); }
  // Eq. (6): the bin of a code.
  long Address(Code code) const { return pow2_ ? long(code & (bins_u_ - 1)) : long(code % bins_u_); }
  // Adds landmark `id` with `code` (bits above K must be zero).
  void Insert(Code code, int id);
  // Appends to `ids` every landmark within Hamming distance `radius` of `query`, nearest first.
  // `masks` must have the index's bits and max_radius >= radius.
  void Lookup(Code query, int radius, const FlipMaskTable& masks, std::vector<int>* ids) const;
  std::vector<int> Lookup(Code query, int radius, const FlipMaskTable& masks) const;
  // Memory in bytes: the table plus the entries.
  long MemoryBytes() const;

  void Write(ModelWriter& writer, const std::string& prefix) const;
  static CodeIndex Read(const ModelReader& reader, const std::string& prefix);

 private:
  CodeIndexOptions options_;
  uint64_t bins_u_ = 1;
  bool pow2_ = false;
  std::vector<int32_t> head_;   // per bin, first entry or -1
  std::vector<int32_t> next_;   // per entry
  std::vector<Code> codes_;     // per entry
  std::vector<int32_t> ids_;    // per entry
};

// The baseline: the indices i with HammingDistance(codes[i], query) <= radius, in index order.
std::vector<int> LinearScan(const std::vector<Code>& codes, Code query, int radius);

// Iterative sampling (§II-B): draws random indices into `codes` (with replacement) until
// `max_hits` draws landed within `radius` of `query` or `max_trials` draws were made; returns
// the hits in the order found (an index may repeat).
std::vector<int> IterativeSample(const std::vector<Code>& codes, Code query, int radius,
                                 int max_hits, long max_trials, FastRandom& random);

}  // namespace slowmark::binary
