// LSH baseline (ICRA 2010 §IV-F; random-hyperplane LSH, Charikar 2002): L hash tables of K
// bits each, every bit the sign of a random Gaussian projection of the standardized descriptor,
// thresholded at the projection's median over the training set (so each bit splits the map in
// half, like a semantic-hashing bit). Table t owns code bits t·K .. t·K + K − 1; K · L ≤ 64.
// Retrieval with LSH is an exact key match in any of the L tables (see CodeRetriever).
#pragma once

#include "localize/binary/binary_code.h"

namespace slowmark::binary {

struct LshOptions {
  int bits_per_table = 8;      // K, bits per hash table
  int tables = 4;              // L, number of hash tables (K · L ≤ 64)
  uint64_t random_seed = 1;    // projections
  void Check() const;
};

class LshHasher : public CodeEncoder {
 public:
  // Learns mean, scale and median thresholds from the rows of `descriptors`.
  static LshHasher Train(const Eigen::MatrixXd& descriptors, const LshOptions& options);
  static LshHasher Read(const ModelReader& reader, const std::string& prefix);

  std::string kind() const override { return "lsh"; }
  int bits() const override { return options_.bits_per_table * options_.tables; }
  int input_dimension() const override { return int(mean_.size()); }
  Code Encode(const Eigen::VectorXd& descriptor) const override;
  void Write(ModelWriter& writer, const std::string& prefix) const override;
  long ParameterBytes() const override;
  const LshOptions& options() const { return options_; }

 private:
  LshOptions options_;
  Eigen::VectorXd mean_, inv_std_;   // standardization
  Eigen::MatrixXd projections_;      // bits × dimension
  Eigen::VectorXd thresholds_;       // per bit
};

}  // namespace slowmark::binary
