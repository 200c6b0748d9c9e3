// Deterministic procedural noise for the simulator's textures.
//
// Value noise on an integer lattice with a 32-bit hash, and band-limited fBm: octaves whose
// wavelength is below the pixel footprint are dropped (and the last one faded), so distant
// textured surfaces do not alias into flicker. All functions are pure and thread-safe.
#pragma once

#include <cmath>
#include <cstdint>

namespace slowmark::sim {

inline uint32_t Hash3(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B9u;
  h ^= uint32_t(x) * 0x85EBCA6Bu;
  h = (h << 13) | (h >> 19);
  h ^= uint32_t(y) * 0xC2B2AE35u;
  h = (h << 11) | (h >> 21);
  h ^= uint32_t(z) * 0x27D4EB2Fu;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

// Uniform in [0, 1).
inline float HashUnit(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  return float(Hash3(x, y, z, seed) >> 8) * (1.0f / 16777216.0f);
}

inline float Smooth(float t) { return t * t * (3.0f - 2.0f * t); }

// 2D value noise in [0, 1).
inline float ValueNoise2(float x, float y, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int32_t ix = int32_t(fx), iy = int32_t(fy);
  const float tx = Smooth(x - fx), ty = Smooth(y - fy);
  const float a = HashUnit(ix, iy, 0, seed), b = HashUnit(ix + 1, iy, 0, seed);
  const float c = HashUnit(ix, iy + 1, 0, seed), d = HashUnit(ix + 1, iy + 1, 0, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// 3D value noise in [0, 1).
inline float ValueNoise3(float x, float y, float z, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const int32_t ix = int32_t(fx), iy = int32_t(fy), iz = int32_t(fz);
  const float tx = Smooth(x - fx), ty = Smooth(y - fy), tz = Smooth(z - fz);
  float v[2];
  for (int k = 0; k < 2; ++k) {
    const float a = HashUnit(ix, iy, iz + k, seed), b = HashUnit(ix + 1, iy, iz + k, seed);
    const float c = HashUnit(ix, iy + 1, iz + k, seed), d = HashUnit(ix + 1, iy + 1, iz + k, seed);
    const float ab = a + (b - a) * tx, cd = c + (d - c) * tx;
    v[k] = ab + (cd - ab) * ty;
  }
  return v[0] + (v[1] - v[0]) * tz;
}

// Band-limited fBm in about [0, 1): base frequency `freq` (cycles per metre), `octaves`
// doublings, dropping octaves finer than the footprint (m).
inline float Fbm2(float x, float y, float freq, int octaves, float footprint, uint32_t seed) {
  float sum = 0, norm = 0, amp = 1;
  for (int o = 0; o < octaves; ++o) {
    const float fade = 1.0f - std::fmin(1.0f, std::fmax(0.0f, (freq * footprint - 0.25f) * 4.0f));
    if (fade <= 0) break;
    sum += amp * fade * ValueNoise2(x * freq, y * freq, seed + uint32_t(o) * 101u);
    norm += amp * fade;
    freq *= 2.0f;
    amp *= 0.5f;
  }
  // Normalising by the kept weight keeps the mean at 0.5 however many octaves are dropped.
  return norm > 0 ? sum / norm : 0.5f;
}

inline float Fbm3(float x, float y, float z, float freq, int octaves, float footprint,
                  uint32_t seed) {
  float sum = 0, norm = 0, amp = 1;
  for (int o = 0; o < octaves; ++o) {
    const float fade = 1.0f - std::fmin(1.0f, std::fmax(0.0f, (freq * footprint - 0.25f) * 4.0f));
    if (fade <= 0) break;
    sum += amp * fade * ValueNoise3(x * freq, y * freq, z * freq, seed + uint32_t(o) * 101u);
    norm += amp * fade;
    freq *= 2.0f;
    amp *= 0.5f;
  }
  return norm > 0 ? sum / norm : 0.5f;
}

// Anti-aliased step: 0 below edge, 1 above, blended over `width`.
inline float SoftStep(float edge, float x, float width) {
  const float w = std::fmax(width, 1e-5f);
  const float t = std::fmin(1.0f, std::fmax(0.0f, (x - edge) / w + 0.5f));
  return t;
}

}  // namespace slowmark::sim
