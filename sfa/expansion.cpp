#include "sfa/expansion.h"

#include "core/error.h"

namespace slowmark::sfa {

int ExpandedDim(int n, int degree) {
  SLOWMARK_CHECK(n >= 0 && degree >= 1 && degree <= 3) << "n " << n << " degree " << degree;
  long dim = n;
  if (degree >= 2) dim += long(n) * (n + 1) / 2;
  if (degree >= 3) dim += long(n) * (n + 1) * (n + 2) / 6;
  return int(dim);
}

namespace {
// Writes the monomials of one row; `out` has ExpandedDim(n, degree) entries.
void ExpandRow(const double* x, int n, int degree, double* out) {
  int k = 0;
  for (int i = 0; i < n; ++i) out[k++] = x[i];
  if (degree >= 2) {
    for (int i = 0; i < n; ++i) {
      const double xi = x[i];
      for (int j = i; j < n; ++j) out[k++] = xi * x[j];
    }
  }
  if (degree >= 3) {
    for (int i = 0; i < n; ++i) {
      for (int j = i; j < n; ++j) {
        const double xij = x[i] * x[j];
        for (int l = j; l < n; ++l) out[k++] = xij * x[l];
      }
    }
  }
}
}  // namespace

void PolynomialExpandInto(const Eigen::Ref<const RowMatrix>& x, int degree, Eigen::Ref<RowMatrix> out) {
  const int n = int(x.cols());
  const int dim = ExpandedDim(n, degree);
  SLOWMARK_CHECK(out.rows() == x.rows() && out.cols() == dim)
      << "output " << out.rows() << "x" << out.cols() << ", expected " << x.rows() << "x" << dim;
  for (Eigen::Index r = 0; r < x.rows(); ++r) ExpandRow(x.row(r).data(), n, degree, out.row(r).data());
}

RowMatrix PolynomialExpand(const Eigen::Ref<const RowMatrix>& x, int degree) {
  RowMatrix out(x.rows(), ExpandedDim(int(x.cols()), degree));
  PolynomialExpandInto(x, degree, out);
  return out;
}

}  // namespace slowmark::sfa
