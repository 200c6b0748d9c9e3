// A small, fast, seedable random generator for the particle filter's hot loops
// (xoshiro256**, Blackman & Vigna 2018), with uniform integers by multiply-shift and standard
// normals from a 2^16-entry table of the normal distribution's quantiles at (i + ½) / 2^16
// interpolated with a second uniform draw (error of the sampled distribution < 1e-4 in the
// CDF; tails are cut at |z| ≈ 4.3). Deterministic for a seed; not thread-safe (one per thread).
#pragma once

#include <cstdint>

namespace slowmark::binary {

class FastRandom {
 public:
  explicit FastRandom(uint64_t seed = 1);
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  double Uniform() { return double(Next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  // Uniform integer in [0, n), n >= 1.
  uint32_t Below(uint32_t n) { return uint32_t(((Next() >> 32) * uint64_t(n)) >> 32); }
  double Normal();  // standard normal

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace slowmark::binary
