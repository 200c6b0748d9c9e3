#include "localize/binary/rbm.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {
namespace {

Eigen::MatrixXd Sigmoid(const Eigen::MatrixXd& z) {
  return (1.0 + (-z.array()).exp()).inverse().matrix();
}

Eigen::MatrixXd RandomNormal(long rows, long cols, double sd, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0, sd);
  Eigen::MatrixXd m(rows, cols);
  for (long i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

// Bernoulli samples of probabilities `p`.
Eigen::MatrixXd SampleBernoulli(const Eigen::MatrixXd& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0, 1);
  Eigen::MatrixXd s(p.rows(), p.cols());
  for (long i = 0; i < p.size(); ++i) s.data()[i] = uniform(rng) < p.data()[i] ? 1.0 : 0.0;
  return s;
}

std::vector<long> Shuffled(long n, std::mt19937_64& rng) {
  std::vector<long> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

Eigen::MatrixXd Rows(const Eigen::MatrixXd& data, const std::vector<long>& order, long begin,
                     long end) {
  Eigen::MatrixXd batch(end - begin, data.cols());
  for (long i = begin; i < end; ++i) batch.row(i - begin) = data.row(order[size_t(i)]);
  return batch;
}

Eigen::MatrixXd Apply(const SemanticHasher::Layer& layer, const Eigen::MatrixXd& in) {
  Eigen::MatrixXd z = in * layer.weights;
  z.rowwise() += layer.bias;
  return layer.linear ? z : Sigmoid(z);
}

// Adam state for one matrix.
struct Adam {
  Eigen::MatrixXd m, v;
  void Step(Eigen::MatrixXd& param, const Eigen::MatrixXd& grad, double lr, long t) {
    if (m.size() == 0) {
      m = Eigen::MatrixXd::Zero(param.rows(), param.cols());
      v = m;
    }
    constexpr double b1 = 0.9, b2 = 0.999, eps = 1e-8;
    m = b1 * m + (1 - b1) * grad;
    v = b2 * v + (1 - b2) * grad.cwiseProduct(grad);
    const double c1 = 1 - std::pow(b1, double(t)), c2 = 1 - std::pow(b2, double(t));
    param.array() -= lr * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
  }
};

}  // namespace

void RbmOptions::Check() const {
  const char* o = "RbmOptions";
  CheckOption(epochs >= 0 && epochs <= kMaxIterations, o, "epochs", "must be 0..1000000", epochs);
  CheckOption(batch_size >= 1 && batch_size <= 1000000, o, "batch_size", "must be 1..1000000", batch_size);
  CheckOption(cd_k >= 1 && cd_k <= 1000, o, "cd_k", "must be 1..1000", cd_k);
  CheckOption(learning_rate > 0, o, "learning_rate", "must be > 0", learning_rate);
  CheckOption(initial_momentum >= 0 && initial_momentum < 1, o, "initial_momentum",
              "must be in [0, 1)", initial_momentum);
  CheckOption(final_momentum >= 0 && final_momentum < 1, o, "final_momentum",
              "must be in [0, 1)", final_momentum);
  CheckOption(momentum_epochs >= 0 && momentum_epochs <= kMaxIterations, o, "momentum_epochs",
              "must be 0..1000000", momentum_epochs);
  CheckOption(weight_decay >= 0, o, "weight_decay", "must be >= 0", weight_decay);
}

void FineTuneOptions::Check() const {
  const char* o = "FineTuneOptions";
  CheckOption(epochs >= 0 && epochs <= kMaxIterations, o, "epochs", "must be 0..1000000", epochs);
  CheckOption(batch_size >= 1 && batch_size <= 1000000, o, "batch_size", "must be 1..1000000", batch_size);
  CheckOption(learning_rate > 0, o, "learning_rate", "must be > 0", learning_rate);
  CheckOption(code_noise >= 0, o, "code_noise", "must be >= 0", code_noise);
  CheckOption(weight_decay >= 0, o, "weight_decay", "must be >= 0", weight_decay);
}

void SemanticHashingOptions::Check() const {
  CheckOption(bits >= 8 && bits <= kMaxBits, "SemanticHashingOptions", "bits", "must be in 8..64",
              bits);
  for (int h : hidden)
    CheckOption(h >= 1, "SemanticHashingOptions", "hidden", "sizes must be >= 1", h);
  gaussian_rbm.Check();
  binary_rbm.Check();
  fine_tune.Check();
}

Eigen::MatrixXd Rbm::HiddenProbabilities(const Eigen::MatrixXd& v) const {
  Eigen::MatrixXd z = v * weights;
  z.rowwise() += hidden_bias;
  return Sigmoid(z);
}

Eigen::MatrixXd Rbm::VisibleMeans(const Eigen::MatrixXd& h) const {
  Eigen::MatrixXd z = h * weights.transpose();
  z.rowwise() += visible_bias;
  return gaussian_visible ? z : Sigmoid(z);
}

double Rbm::ReconstructionError(const Eigen::MatrixXd& v) const {
  return (VisibleMeans(HiddenProbabilities(v)) - v).squaredNorm() / double(v.size());
}

Rbm TrainRbm(const Eigen::MatrixXd& data, int hidden, bool gaussian_visible,
             const RbmOptions& options, std::vector<double>* errors) {
  options.Check();
  if (data.rows() < 1 || hidden < 1) throw Error("TrainRbm: need data and hidden units");
  std::mt19937_64 rng(options.random_seed);
  Rbm rbm;
  rbm.gaussian_visible = gaussian_visible;
  rbm.weights = RandomNormal(data.cols(), hidden, 0.01, rng);
  rbm.hidden_bias = Eigen::RowVectorXd::Zero(hidden);
  if (gaussian_visible) {
    rbm.visible_bias = data.colwise().mean();
  } else {
    const Eigen::RowVectorXd p = data.colwise().mean().cwiseMax(1e-3).cwiseMin(1 - 1e-3);
    rbm.visible_bias = (p.array() / (1 - p.array())).log().matrix();
  }
  Eigen::MatrixXd dw = Eigen::MatrixXd::Zero(data.cols(), hidden);
  Eigen::RowVectorXd dbv = Eigen::RowVectorXd::Zero(data.cols());
  Eigen::RowVectorXd dbh = Eigen::RowVectorXd::Zero(hidden);
  if (errors) errors->assign(1, rbm.ReconstructionError(data));
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    const double momentum =
        epoch < options.momentum_epochs ? options.initial_momentum : options.final_momentum;
    const std::vector<long> order = Shuffled(data.rows(), rng);
    for (long begin = 0; begin < data.rows(); begin += options.batch_size) {
      const long end = std::min<long>(data.rows(), begin + options.batch_size);
      const Eigen::MatrixXd v0 = Rows(data, order, begin, end);
      const Eigen::MatrixXd h0 = rbm.HiddenProbabilities(v0);
      Eigen::MatrixXd hk = h0, vk;
      for (int k = 0; k < options.cd_k; ++k) {
        vk = rbm.VisibleMeans(SampleBernoulli(hk, rng));
        hk = rbm.HiddenProbabilities(vk);
      }
      const double scale = 1.0 / double(end - begin);
      const Eigen::MatrixXd grad_w = (v0.transpose() * h0 - vk.transpose() * hk) * scale;
      dw = momentum * dw +
           options.learning_rate * (grad_w - options.weight_decay * rbm.weights);
      dbv = momentum * dbv + options.learning_rate * scale *
                                 (v0.colwise().sum() - vk.colwise().sum());
      dbh = momentum * dbh + options.learning_rate * scale *
                                 (h0.colwise().sum() - hk.colwise().sum());
      rbm.weights += dw;
      rbm.visible_bias += dbv;
      rbm.hidden_bias += dbh;
    }
    SLOWMARK_CHECK(rbm.weights.allFinite()) << "RBM training diverged (lower learning_rate)";
    if (errors) errors->push_back(rbm.ReconstructionError(data));
  }
  return rbm;
}

Eigen::MatrixXd SemanticHasher::Standardize(const Eigen::MatrixXd& x) const {
  SLOWMARK_CHECK(x.cols() == mean_.size()) << "semantic hashing input dimension";
  return (x.rowwise() - mean_).array().rowwise() * inv_std_.array();
}

SemanticHasher SemanticHasher::Train(const Eigen::MatrixXd& x,
                                     const SemanticHashingOptions& options,
                                     SemanticHashingReport* report) {
  options.Check();
  if (x.rows() < 2) throw Error("SemanticHasher::Train: need at least 2 descriptors");
  SemanticHasher h;
  h.mean_ = x.colwise().mean();
  const Eigen::RowVectorXd sd =
      ((x.rowwise() - h.mean_).array().square().colwise().sum() / double(x.rows() - 1)).sqrt();
  h.inv_std_ = sd.unaryExpr([](double s) { return s > 1e-12 ? 1.0 / s : 0.0; });
  const Eigen::MatrixXd z = h.Standardize(x);

  // Greedy pre-training.
  std::vector<int> sizes = options.hidden;
  sizes.push_back(options.bits);
  Eigen::MatrixXd input = z;
  std::vector<Rbm> rbms;
  for (size_t l = 0; l < sizes.size(); ++l) {
    RbmOptions o = l == 0 ? options.gaussian_rbm : options.binary_rbm;
    o.random_seed += l;
    std::vector<double> errors;
    rbms.push_back(TrainRbm(input, sizes[l], l == 0, o, &errors));
    if (report) report->pretrain_errors.push_back(errors);
    input = rbms.back().HiddenProbabilities(input);
  }
  // Unroll into an autoencoder.
  for (const Rbm& rbm : rbms) h.encoder_.push_back({rbm.weights, rbm.hidden_bias, false});
  for (size_t l = rbms.size(); l-- > 0;)
    h.decoder_.push_back({rbms[l].weights.transpose(), rbms[l].visible_bias, l == 0});

  // Fine-tuning by back-propagation (see the header for the objective).
  const FineTuneOptions& ft = options.fine_tune;
  std::mt19937_64 rng(ft.random_seed);
  std::normal_distribution<double> noise(0, ft.code_noise);
  std::vector<Layer*> layers;
  for (Layer& l : h.encoder_) layers.push_back(&l);
  for (Layer& l : h.decoder_) layers.push_back(&l);
  const size_t code_layer = h.encoder_.size() - 1;
  std::vector<Adam> adam_w(layers.size()), adam_b(layers.size());
  if (report) report->fine_tune_loss.assign(1, h.ReconstructionError(x));
  long step = 0;
  for (int epoch = 0; epoch < ft.epochs; ++epoch) {
    const std::vector<long> order = Shuffled(z.rows(), rng);
    for (long begin = 0; begin < z.rows(); begin += ft.batch_size) {
      const long end = std::min<long>(z.rows(), begin + ft.batch_size);
      const Eigen::MatrixXd batch = Rows(z, order, begin, end);
      std::vector<Eigen::MatrixXd> act{batch};
      for (size_t l = 0; l < layers.size(); ++l) {
        Eigen::MatrixXd pre = act.back() * layers[l]->weights;
        pre.rowwise() += layers[l]->bias;
        if (l == code_layer && ft.code_noise > 0)
          for (long i = 0; i < pre.size(); ++i) pre.data()[i] += noise(rng);
        act.push_back(layers[l]->linear ? pre : Sigmoid(pre));
      }
      ++step;
      Eigen::MatrixXd delta = (act.back() - batch) / double(end - begin);
      for (size_t l = layers.size(); l-- > 0;) {
        if (!layers[l]->linear)
          delta = delta.cwiseProduct(act[l + 1].cwiseProduct(
              (1.0 - act[l + 1].array()).matrix()));
        const Eigen::MatrixXd grad_w =
            act[l].transpose() * delta + ft.weight_decay * layers[l]->weights;
        const Eigen::MatrixXd grad_b = delta.colwise().sum();
        if (l > 0) delta = delta * layers[l]->weights.transpose();
        adam_w[l].Step(layers[l]->weights, grad_w, ft.learning_rate, step);
        Eigen::MatrixXd bias = layers[l]->bias;
        adam_b[l].Step(bias, grad_b, ft.learning_rate, step);
        layers[l]->bias = bias;
      }
    }
    SLOWMARK_CHECK(h.encoder_.back().weights.allFinite()) << "fine-tuning diverged";
    if (report) report->fine_tune_loss.push_back(h.ReconstructionError(x));
  }
  h.thresholds_ = ColumnMedians(h.CodeActivations(x)).transpose();
  return h;
}

Eigen::MatrixXd SemanticHasher::CodeActivations(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd a = Standardize(x);
  for (const Layer& l : encoder_) a = Apply(l, a);
  return a;
}

double SemanticHasher::ReconstructionError(const Eigen::MatrixXd& x) const {
  const Eigen::MatrixXd z = Standardize(x);
  Eigen::MatrixXd a = z;
  for (const Layer& l : encoder_) a = Apply(l, a);
  for (const Layer& l : decoder_) a = Apply(l, a);
  return (a - z).squaredNorm() / double(z.size());
}

Code SemanticHasher::Encode(const Eigen::VectorXd& d) const {
  const Eigen::RowVectorXd a = CodeActivations(d.transpose());
  Code code = 0;
  for (int b = 0; b < bits(); ++b)
    if (a[b] > thresholds_[b]) code |= Code(1) << b;
  return code;
}

void SemanticHasher::Write(ModelWriter& w, const std::string& prefix) const {
  nlohmann::json layers = nlohmann::json::array();
  for (const Layer& l : encoder_) layers.push_back({{"part", "encoder"}, {"linear", l.linear}});
  for (const Layer& l : decoder_) layers.push_back({{"part", "decoder"}, {"linear", l.linear}});
  w.meta()[prefix] = {{"kind", kind()},
                      {"bits", bits()},
                      {"encoder_layers", encoder_.size()},
                      {"decoder_layers", decoder_.size()},
                      {"layers", layers}};
  w.Put(prefix + ".mean", mean_);
  w.Put(prefix + ".inv_std", inv_std_);
  w.Put(prefix + ".thresholds", thresholds_);
  auto put = [&](const std::vector<Layer>& ls, const std::string& part) {
    for (size_t i = 0; i < ls.size(); ++i) {
      w.Put(prefix + "." + part + std::to_string(i) + ".weights", ls[i].weights);
      w.Put(prefix + "." + part + std::to_string(i) + ".bias", ls[i].bias);
    }
  };
  put(encoder_, "encoder");
  put(decoder_, "decoder");
}

SemanticHasher SemanticHasher::Read(const ModelReader& r, const std::string& prefix) {
  const auto m = r.Meta<nlohmann::json>(r.meta(), prefix);
  SemanticHasher h;
  const int bits = r.Meta<int>(m, "bits");
  const auto n_enc = r.Meta<size_t>(m, "encoder_layers"), n_dec = r.Meta<size_t>(m, "decoder_layers");
  const auto layers = r.Meta<nlohmann::json>(m, "layers");
  if (bits < 8 || bits > kMaxBits || n_enc < 1 || n_dec != n_enc || layers.size() != n_enc + n_dec)
    throw Error((r.dir() / "model.json").string() + ": field '" + prefix +
                "': inconsistent layer counts or bits");
  h.mean_ = r.Get(prefix + ".mean", 1, -1);
  const long dim = h.mean_.size();
  h.inv_std_ = r.Get(prefix + ".inv_std", 1, dim);
  h.thresholds_ = r.Get(prefix + ".thresholds", 1, bits);
  long in = dim;
  auto get = [&](std::vector<Layer>& ls, const std::string& part, size_t n, size_t first) {
    for (size_t i = 0; i < n; ++i) {
      const std::string name = prefix + "." + part + std::to_string(i);
      Layer l;
      l.weights = r.Get(name + ".weights", in, -1);
      l.bias = r.Get(name + ".bias", 1, l.weights.cols());
      l.linear = r.Meta<bool>(layers[first + i], "linear");
      in = l.weights.cols();
      ls.push_back(std::move(l));
    }
  };
  get(h.encoder_, "encoder", n_enc, 0);
  if (in != bits) throw Error((r.dir() / "arrays.bin").string() + ": " + prefix + ": code layer size");
  get(h.decoder_, "decoder", n_dec, n_enc);
  if (in != dim) throw Error((r.dir() / "arrays.bin").string() + ": " + prefix + ": output size");
  return h;
}

long SemanticHasher::ParameterBytes() const {
  long n = mean_.size() + inv_std_.size() + thresholds_.size();
  for (const Layer& l : encoder_) n += l.weights.size() + l.bias.size();
  return n * long(sizeof(double));  // the encoder is all a robot needs to make codes
}

}  // namespace slowmark::binary
