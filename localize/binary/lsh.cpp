#include "localize/binary/lsh.h"

#include <algorithm>
#include <random>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {

void LshOptions::Check() const {
  const char* o = "LshOptions";
  CheckOption(bits_per_table >= 1 && bits_per_table <= kMaxBits, o, "bits_per_table",
              "must be in 1..64", bits_per_table);
  CheckOption(tables >= 1 && bits_per_table * tables <= kMaxBits, o, "tables",
              "must be >= 1 with bits_per_table * tables <= 64", tables);
}

LshHasher LshHasher::Train(const Eigen::MatrixXd& x, const LshOptions& options) {
  options.Check();
  if (x.rows() < 2 || x.cols() < 1) throw Error("LshHasher::Train: need at least 2 descriptors");
  LshHasher h;
  h.options_ = options;
  h.mean_ = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - h.mean_.transpose();
  const Eigen::VectorXd sd =
      (centred.array().square().colwise().sum() / double(x.rows() - 1)).sqrt().transpose();
  h.inv_std_ = sd.unaryExpr([](double s) { return s > 1e-12 ? 1.0 / s : 0.0; });
  std::mt19937_64 rng(options.random_seed);
  std::normal_distribution<double> normal;
  h.projections_.resize(h.bits(), x.cols());
  for (long r = 0; r < h.projections_.rows(); ++r)
    for (long c = 0; c < h.projections_.cols(); ++c) h.projections_(r, c) = normal(rng);
  const Eigen::MatrixXd projected =
      (centred * h.inv_std_.asDiagonal()) * h.projections_.transpose();
  h.thresholds_ = ColumnMedians(projected);
  return h;
}

Code LshHasher::Encode(const Eigen::VectorXd& d) const {
  SLOWMARK_CHECK(d.size() == mean_.size()) << "LSH input dimension";
  const Eigen::VectorXd z = (d - mean_).cwiseProduct(inv_std_);
  const Eigen::VectorXd p = projections_ * z;
  Code code = 0;
  for (int b = 0; b < bits(); ++b)
    if (p[b] > thresholds_[b]) code |= Code(1) << b;
  return code;
}

void LshHasher::Write(ModelWriter& w, const std::string& prefix) const {
  w.meta()[prefix] = {{"kind", kind()},
                      {"bits_per_table", options_.bits_per_table},
                      {"tables", options_.tables},
                      {"random_seed", options_.random_seed}};
  w.Put(prefix + ".mean", mean_);
  w.Put(prefix + ".inv_std", inv_std_);
  w.Put(prefix + ".projections", projections_);
  w.Put(prefix + ".thresholds", thresholds_);
}

LshHasher LshHasher::Read(const ModelReader& r, const std::string& prefix) {
  const auto m = r.Meta<nlohmann::json>(r.meta(), prefix);
  LshHasher h;
  h.options_.bits_per_table = r.Meta<int>(m, "bits_per_table");
  h.options_.tables = r.Meta<int>(m, "tables");
  h.options_.random_seed = r.Meta<uint64_t>(m, "random_seed");
  h.options_.Check();
  h.mean_ = r.Get(prefix + ".mean", -1, 1);
  const long dim = h.mean_.size();
  h.inv_std_ = r.Get(prefix + ".inv_std", dim, 1);
  h.projections_ = r.Get(prefix + ".projections", h.bits(), dim);
  h.thresholds_ = r.Get(prefix + ".thresholds", h.bits(), 1);
  return h;
}

long LshHasher::ParameterBytes() const {
  return long(sizeof(double)) * (2 * mean_.size() + projections_.size() + thresholds_.size());
}

}  // namespace slowmark::binary
