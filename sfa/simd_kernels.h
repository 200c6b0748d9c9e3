// Dense kernels of the sfa layer compiled for AVX2 + FMA (see sfa/CMakeLists.txt), with a
// raw-pointer interface so no Eigen type crosses into code compiled for another instruction set.
// Callers check Available() and otherwise use their portable Eigen code; both compute the same
// sums (they may differ in the last bits of rounding).
#pragma once

namespace slowmark::sfa::simd {

// True when the kernels were compiled with AVX2/FMA and this CPU supports both.
bool Available();

// sum += xᵀ·x on the lower triangle (and diagonal) of sum, where x is n × d row-major with row
// stride ldx, and sum is d × d column-major with leading dimension ld_sum.
void AddGramLower(const double* x, long n, long d, long ldx, double* sum, long ld_sum);

// y = x·w, x n × d row-major (row stride ldx), w d × k column-major (leading dim ldw),
// y n × k row-major (row stride ldy).
void MatMul(const double* x, long n, long d, long ldx, const double* w, long k, long ldw, double* y, long ldy);

// Solves a·x = b for a symmetric positive definite d × d matrix a (column-major, leading
// dimension lda; only its lower triangle is read, and it is overwritten by the Cholesky factor)
// and b d × k (column-major, leading dimension ldb), which is overwritten by x. A blocked
// Cholesky factorization (LLT). Returns false, with b unspecified, when a is not positive
// definite to working precision.
bool CholeskySolveInPlace(double* a, long d, long lda, double* b, long k, long ldb);

}  // namespace slowmark::sfa::simd
