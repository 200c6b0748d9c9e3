#include "localize/binary/binary_code.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace slowmark::binary {

Eigen::MatrixXd CodesToMatrix(const std::vector<Code>& codes) {
  Eigen::MatrixXd m(long(codes.size()), 2);
  for (size_t i = 0; i < codes.size(); ++i) {
    m(long(i), 0) = double(codes[i] & 0xffffffffu);
    m(long(i), 1) = double(codes[i] >> 32);
  }
  return m;
}

std::vector<Code> MatrixToCodes(const Eigen::MatrixXd& m, const std::string& where) {
  if (m.cols() != 2) throw Error(where + ": code matrix must have 2 columns");
  std::vector<Code> codes(size_t(m.rows()));
  for (long i = 0; i < m.rows(); ++i) {
    const double lo = m(i, 0), hi = m(i, 1);
    if (!(lo >= 0 && lo <= 4294967295.0 && hi >= 0 && hi <= 4294967295.0) ||
        lo != std::floor(lo) || hi != std::floor(hi))
      throw Error(where + ": row " + std::to_string(i) + " is not a 64-bit code");
    codes[size_t(i)] = (Code(hi) << 32) | Code(lo);
  }
  return codes;
}

// Median of each column (the per-bit threshold).
Eigen::VectorXd ColumnMedians(const Eigen::MatrixXd& values) {
  Eigen::VectorXd medians(values.cols());
  std::vector<double> column(size_t(values.rows()));
  for (long c = 0; c < values.cols(); ++c) {
    for (long r = 0; r < values.rows(); ++r) column[size_t(r)] = values(r, c);
    auto mid = column.begin() + long(column.size() / 2);
    std::nth_element(column.begin(), mid, column.end());
    medians[c] = *mid;
  }
  return medians;
}

std::vector<Code> CodeEncoder::EncodeRows(const Eigen::MatrixXd& descriptors) const {
  std::vector<Code> codes(size_t(descriptors.rows()));
  for (long i = 0; i < descriptors.rows(); ++i)
    codes[size_t(i)] = Encode(descriptors.row(i).transpose());
  return codes;
}

}  // namespace slowmark::binary
