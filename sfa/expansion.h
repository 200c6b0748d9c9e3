// Polynomial expansions used by SFA nodes and the regressor (ICIAP §3.2: nonlinear SFA is
// linear SFA on an expanded signal; MDP's QuadraticExpansionNode / PolynomialExpansionNode).
//
// Order of the monomials (as in MDP): first the inputs x_0..x_{n-1}, then for degree 2 the
// products x_i·x_j for i <= j in row-major order (x_0², x_0x_1, ..., x_0x_{n-1}, x_1², ...),
// then for degree 3 the products x_i·x_j·x_k for i <= j <= k in the same lexicographic order.
#pragma once

#include "sfa/linear_sfa.h"

namespace slowmark::sfa {

// Number of monomials of degree 1..degree in n variables (n + n(n+1)/2 for degree 2).
int ExpandedDim(int n, int degree);

// Expands every row of x into out (x.rows() × ExpandedDim(x.cols(), degree)); degree 1..3.
void PolynomialExpandInto(const Eigen::Ref<const RowMatrix>& x, int degree, Eigen::Ref<RowMatrix> out);
RowMatrix PolynomialExpand(const Eigen::Ref<const RowMatrix>& x, int degree);

// The quadratic expansion: n + n(n+1)/2 outputs.
inline int QuadraticDim(int n) { return ExpandedDim(n, 2); }
inline RowMatrix QuadraticExpand(const Eigen::Ref<const RowMatrix>& x) { return PolynomialExpand(x, 2); }

}  // namespace slowmark::sfa
