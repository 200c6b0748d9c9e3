// Binary codes (ICRA 2010 eq. (1)): a K-bit word C = [c^1 .. c^K] with c^i stored in bit i−1
// of a 64-bit integer (so eq. (6)'s address Σ c^i 2^(i−1) is the integer itself), K ≤ 64.
//
// CodeEncoder is what turns a descriptor (GIST) into a code: semantic hashing (rbm.h) and LSH
// (lsh.h) implement it; encoder_factory.h reads either back. Encoders save into a model folder
// through core/model_folder.h (docs/design.md §4): matrices under "<prefix>.<name>", metadata
// under meta()[prefix].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/model_folder.h"

namespace slowmark::binary {

using Code = std::uint64_t;
inline constexpr int kMaxBits = 64;

inline int HammingDistance(Code a, Code b) { return __builtin_popcountll(a ^ b); }
// The mask of the lowest `bits` bits (bits in 0..64).
inline Code LowMask(int bits) { return bits >= 64 ? ~Code(0) : (Code(1) << bits) - 1; }

// Codes <-> an n × 2 float64 matrix of the low and high 32-bit halves (exact in float64),
// for storing codes with ModelWriter.
Eigen::MatrixXd CodesToMatrix(const std::vector<Code>& codes);
std::vector<Code> MatrixToCodes(const Eigen::MatrixXd& matrix, const std::string& where);

// The median of each column (per-bit thresholds).
Eigen::VectorXd ColumnMedians(const Eigen::MatrixXd& values);

class CodeEncoder {
 public:
  virtual ~CodeEncoder() = default;
  virtual std::string kind() const = 0;       // "semantic" or "lsh"
  virtual int bits() const = 0;               // K
  virtual int input_dimension() const = 0;
  // The code of one descriptor (length input_dimension()).
  virtual Code Encode(const Eigen::VectorXd& descriptor) const = 0;
  // The codes of the rows of `descriptors`.
  std::vector<Code> EncodeRows(const Eigen::MatrixXd& descriptors) const;
  // Stores the encoder under `prefix` (matrices "<prefix>.*", metadata meta()[prefix]).
  virtual void Write(ModelWriter& writer, const std::string& prefix) const = 0;
  // Memory of the encoder's parameters, bytes (the "vocabulary" cost of §IV-G).
  virtual long ParameterBytes() const = 0;
};

}  // namespace slowmark::binary
