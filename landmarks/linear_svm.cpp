#include "landmarks/linear_svm.h"

#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <random>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"

namespace slowmark {

void LinearSvmOptions::Check() const {
  CheckOption(c > 0, "LinearSvmOptions", "c", "must be > 0", c);
  CheckOption(positive_weight >= 0, "LinearSvmOptions", "positive_weight",
              "must be >= 0 (0 = balance)", positive_weight);
  CheckOption(max_epochs >= 1 && max_epochs <= kMaxIterations, "LinearSvmOptions", "max_epochs",
              "must be 1..1000000", max_epochs);
  CheckOption(tolerance > 0, "LinearSvmOptions", "tolerance", "must be > 0", tolerance);
  CheckOption(bias_feature > 0, "LinearSvmOptions", "bias_feature", "must be > 0", bias_feature);
}

double LinearSvm::Score(const float* x) const {
  return double(Eigen::Map<const Eigen::VectorXf>(x, Eigen::Index(w.size())).dot(
             Eigen::Map<const Eigen::VectorXf>(w.data(), Eigen::Index(w.size())))) + b;
}

LinearSvm TrainLinearSvm(const std::vector<float>& x, int dims, const std::vector<int>& y,
                         const LinearSvmOptions& options) {
  options.Check();
  const size_t n = y.size();
  SLOWMARK_CHECK(dims > 0 && x.size() == n * size_t(dims)) << "x is not n x dims";
  const long positives = std::count(y.begin(), y.end(), 1);
  SLOWMARK_CHECK(positives > 0 && positives < long(n)) << "need positives and negatives";
  const double pos_c = options.c * (options.positive_weight > 0 ? options.positive_weight
                                                                 : double(long(n) - positives) / double(positives));
  Eigen::VectorXf w = Eigen::VectorXf::Zero(dims);
  double wb = 0;  // weight of the bias feature
  const double bf = options.bias_feature;
  std::vector<double> alpha(n, 0.0), qii(n);
  for (size_t i = 0; i < n; ++i)
    qii[i] = double(Eigen::Map<const Eigen::VectorXf>(&x[i * dims], dims).squaredNorm()) + bf * bf;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(options.random_seed);
  LinearSvm svm;
  for (int epoch = 0; epoch < options.max_epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double max_pg = -1e30, min_pg = 1e30;
    for (size_t i : order) {
      const Eigen::Map<const Eigen::VectorXf> xi(&x[i * dims], dims);
      const double yi = y[i] > 0 ? 1.0 : -1.0;
      const double ci = y[i] > 0 ? pos_c : options.c;
      const double g = yi * (double(w.dot(xi)) + wb * bf) - 1.0;
      double pg = g;
      if (alpha[i] <= 0) pg = std::min(g, 0.0);
      else if (alpha[i] >= ci) pg = std::max(g, 0.0);
      max_pg = std::max(max_pg, pg);
      min_pg = std::min(min_pg, pg);
      if (std::abs(pg) < 1e-12) continue;
      const double old = alpha[i];
      alpha[i] = std::clamp(old - g / qii[i], 0.0, ci);
      const double step = (alpha[i] - old) * yi;
      w += float(step) * xi;
      wb += step * bf;
    }
    svm.epochs = epoch + 1;
    if (max_pg - min_pg < options.tolerance) break;
  }
  svm.w.assign(w.data(), w.data() + dims);
  svm.b = float(wb * bf);
  return svm;
}

}  // namespace slowmark
