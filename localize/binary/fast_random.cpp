#include "localize/binary/fast_random.h"

#include <cmath>
#include <vector>

namespace slowmark::binary {
namespace {

constexpr int kTableBits = 16;

// Quantiles of N(0, 1) at (i + 1/2) / 2^16 by bisection on erfc, computed once.
const std::vector<double>& NormalQuantiles() {
  static const std::vector<double> table = [] {
    const int n = 1 << kTableBits;
    std::vector<double> q(size_t(n) + 1);
    for (int i = 0; i < n; ++i) {
      const double p = (i + 0.5) / n;
      double lo = -9, hi = 9;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[size_t(i)] = 0.5 * (lo + hi);
    }
    q[size_t(n)] = q[size_t(n) - 1];
    return q;
  }();
  return table;
}

}  // namespace

FastRandom::FastRandom(uint64_t seed) {
  uint64_t x = seed;
  for (uint64_t& s : s_) {  // SplitMix64 seeding
    uint64_t z = (x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    s = z ^ (z >> 31);
  }
  NormalQuantiles();
}

double FastRandom::Normal() {
  static const double* q = NormalQuantiles().data();
  const uint64_t r = Next();
  const uint32_t i = uint32_t(r >> (64 - kTableBits));
  const double f = double((r >> 11) & 0x1fffff) * (1.0 / 2097152.0);  // 21 bits
  return q[i] + f * (q[i + 1] - q[i]);
}

}  // namespace slowmark::binary
