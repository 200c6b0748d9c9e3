// SLOWMARK_AVX2_CLONES: put before a hot, self-contained function (plain loops, no Eigen) to get
// an AVX2 + FMA clone (x86-64-v3) next to the baseline one; the dynamic loader picks the clone
// the CPU supports (GCC function multiversioning, target_clones), so the build stays portable
// and needs no -march flag. Eigen code cannot use this (its SIMD path is chosen at compile
// time); see sfa/simd_kernels.h for that.
#pragma once

namespace slowmark {

// True when the CPU runs AVX2 and FMA instructions (x86-64 with GCC or clang; false elsewhere).
// For code that dispatches by hand to functions with __attribute__((target("avx2,fma"))).
inline bool HaveAvx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool have = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return have;
#else
  return false;
#endif
}

}  // namespace slowmark

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SLOWMARK_AVX2_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SLOWMARK_AVX2_CLONES
#endif
