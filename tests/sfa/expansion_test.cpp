#include "sfa/expansion.h"

#include <gtest/gtest.h>

namespace slowmark::sfa {
namespace {

TEST(Expansion, Dimensions) {
  EXPECT_EQ(ExpandedDim(3, 1), 3);
  EXPECT_EQ(QuadraticDim(3), 3 + 6);
  EXPECT_EQ(QuadraticDim(16), 16 + 136);
  EXPECT_EQ(ExpandedDim(2, 3), 2 + 3 + 4);
}

TEST(Expansion, QuadraticOrderMatchesMdp) {
  RowMatrix x(1, 3);
  x << 2, 3, 5;
  const RowMatrix e = QuadraticExpand(x);
  ASSERT_EQ(e.cols(), 9);
  const double expected[] = {2, 3, 5, 4, 6, 10, 9, 15, 25};
  for (int k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(e(0, k), expected[k]) << "term " << k;
}

TEST(Expansion, CubicTerms) {
  RowMatrix x(2, 2);
  x << 2, 3, -1, 4;
  const RowMatrix e = PolynomialExpand(x, 3);
  ASSERT_EQ(e.cols(), 9);
  const double expected[] = {2, 3, 4, 6, 9, 8, 12, 18, 27};
  for (int k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(e(0, k), expected[k]) << "term " << k;
  EXPECT_DOUBLE_EQ(e(1, 8), 64);
}

}  // namespace
}  // namespace slowmark::sfa
