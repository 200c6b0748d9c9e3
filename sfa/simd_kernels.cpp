// AVX2/FMA kernels (sfa/simd_kernels.h). This file alone is compiled with -mavx2 -mfma.
//
// It includes its own, renamed copy of Eigen: `Eigen` is #defined to a private namespace before
// the headers are included, so every Eigen template instantiated here gets a different symbol
// name from those of the rest of the program (compiled for SSE2). Otherwise the linker could
// merge an AVX2 instantiation with an SSE2 one of the same name and break alignment or
// instruction-set assumptions. Nothing Eigen-typed leaves this file.
#include "sfa/simd_kernels.h"

#if defined(SLOWMARK_SFA_HAVE_AVX2) && defined(__AVX2__) && defined(__FMA__)
#define Eigen slowmark_sfa_avx2_eigen
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace slowmark::sfa::simd {
namespace {
using RowMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, 0,
                          Eigen::OuterStride<>>;
using ColMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstColMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using RowOutMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, 0,
                             Eigen::OuterStride<>>;
}  // namespace

bool Available() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

void AddGramLower(const double* x, long n, long d, long ldx, double* sum, long ld_sum) {
  const RowMap rows(x, n, d, Eigen::OuterStride<>(ldx));
  ColMap out(sum, d, d, Eigen::OuterStride<>(ld_sum));
  out.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
}

void MatMul(const double* x, long n, long d, long ldx, const double* w, long k, long ldw, double* y, long ldy) {
  const RowMap a(x, n, d, Eigen::OuterStride<>(ldx));
  const ConstColMap b(w, d, k, Eigen::OuterStride<>(ldw));
  RowOutMap c(y, n, k, Eigen::OuterStride<>(ldy));
  c.noalias() = a * b;
}

bool CholeskySolveInPlace(double* a, long d, long lda, double* b, long k, long ldb) {
  ColMap matrix(a, d, d, Eigen::OuterStride<>(lda));
  ColMap rhs(b, d, k, Eigen::OuterStride<>(ldb));
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>> llt(matrix);
  if (llt.info() != Eigen::Success) return false;
  llt.solveInPlace(rhs);
  return true;
}

}  // namespace slowmark::sfa::simd

#else  // kernels not compiled: callers use their portable code

namespace slowmark::sfa::simd {
bool Available() { return false; }
void AddGramLower(const double*, long, long, long, double*, long) {}
void MatMul(const double*, long, long, long, const double*, long, long, double*, long) {}
bool CholeskySolveInPlace(double*, long, long, double*, long, long) { return false; }
}  // namespace slowmark::sfa::simd

#endif
