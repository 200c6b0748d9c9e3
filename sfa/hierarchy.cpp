#include "sfa/hierarchy.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "sfa/expansion.h"
#include "core/parallel_for.h"

namespace slowmark::sfa {
namespace {
constexpr int kTrainStripes = 16;     // field groups with their own moments (fixed: thread-independent)
constexpr int kExecuteRows = 512;     // target rows per execution task
}  // namespace

void LayerOptions::Check() const {
  CheckOption(field_size >= 1 && field_size <= 1024, "LayerOptions", "field_size", "must be 1..1024", field_size);
  CheckOption(stride >= 1 && stride <= field_size, "LayerOptions", "stride", "must be in [1, field_size]", stride);
  node.Check();
}

std::vector<LayerOptions> DefaultLayers() {
  auto layer = [](int field, int stride, int reduce, int out) {
    LayerOptions l;
    l.field_size = field;
    l.stride = stride;
    l.node.reduce_dim = reduce;
    l.node.output_dim = out;
    l.node.degree = 2;
    l.node.noise_std = kDefaultNodeNoise;
    l.node.clip = 4.0;
    return l;
  };
  return {layer(10, 5, 16, 16), layer(5, 2, 24, 24), layer(4, 2, 32, 32), layer(4, 1, 32, 16)};
}

void HierarchyOptions::Check() const {
  CheckOption(input_width >= 1 && input_width <= 4096, "HierarchyOptions", "input_width",
              "must be 1..4096", input_width);
  CheckOption(input_height >= 1 && input_height <= 4096, "HierarchyOptions", "input_height",
              "must be 1..4096", input_height);
  CheckOption(input_channels == 1 || input_channels == 3, "HierarchyOptions", "input_channels", "must be 1 or 3",
              input_channels);
  CheckOption(!layers.empty(), "HierarchyOptions", "layers", "must not be empty", layers.size());
  CheckOption(batch_size >= 1 && batch_size <= 100000, "HierarchyOptions", "batch_size",
              "must be 1..100000", batch_size);
  CheckOption(threads >= 0 && threads <= kMaxThreads, "HierarchyOptions", "threads",
              "must be 0..1024 (0 = all cores)", threads);
  for (const auto& layer : layers) layer.Check();
  LayerShapes(*this);
}

std::vector<LayerShape> LayerShapes(const HierarchyOptions& options) {
  std::vector<LayerShape> shapes;
  int width = options.input_width, height = options.input_height, channels = options.input_channels;
  for (size_t l = 0; l < options.layers.size(); ++l) {
    const LayerOptions& layer = options.layers[l];
    const int f = layer.field_size, s = layer.stride;
    for (int side : {width, height}) {
      if (f > side || (side - f) % s != 0) {
        std::ostringstream msg;
        msg << "HierarchyOptions.layers[" << l << "]: fields of " << f << " nodes every " << s
            << " do not cover a grid side of " << side << " nodes exactly (need (side - field_size) % stride == 0)";
        throw UsageError(msg.str());
      }
    }
    LayerShape shape{width, height, channels, (width - f) / s + 1, (height - f) / s + 1, layer.node.output_dim, f, s};
    shapes.push_back(shape);
    width = shape.out_width;
    height = shape.out_height;
    channels = shape.out_channels;
  }
  return shapes;
}

// ---------------------------------------------------------------------------------------------
InMemoryViews::InMemoryViews(std::vector<std::vector<cv::Mat>> sequences) : sequences_(std::move(sequences)) {}

long InMemoryViews::size() const {
  long n = 0;
  for (const auto& s : sequences_) n += long(s.size());
  return n;
}

void InMemoryViews::ForEachBatch(int max_batch, const std::function<void(const std::vector<cv::Mat>&, bool)>& sink) const {
  SLOWMARK_CHECK(max_batch >= 1) << "max_batch " << max_batch;
  std::vector<cv::Mat> batch;
  for (const auto& sequence : sequences_) {
    for (size_t start = 0; start < sequence.size(); start += size_t(max_batch)) {
      const size_t end = std::min(sequence.size(), start + size_t(max_batch));
      batch.assign(sequence.begin() + long(start), sequence.begin() + long(end));
      sink(batch, end == sequence.size());
    }
  }
}

// ---------------------------------------------------------------------------------------------
namespace {

// Inputs of fields [first, first + count) of a layer: row (q − first)·batch + b, columns
// (dy, dx, channel) in row-major order. Layer 1 reads the pixel batch (one row per view,
// pixels row-major with channels innermost), where a field row is field_size runs of
// field_size·channels contiguous values; higher layers read a grid batch.
void GatherFields(const LayerShape& s, bool pixels, const RowMatrix& grid, int batch, int first, int count,
                  RowMatrix& out) {
  const int c = s.in_channels, f = s.field_size;
  out.resize(Eigen::Index(count) * batch, s.input_dim());
  for (int q = first; q < first + count; ++q) {
    const int fy = q / s.out_width, fx = q % s.out_width;
    const Eigen::Index row0 = Eigen::Index(q - first) * batch;
    if (pixels) {
      const Eigen::Index run = Eigen::Index(f) * c;
      for (int b = 0; b < batch; ++b) {
        double* dst = out.row(row0 + b).data();
        const double* view = grid.row(b).data();
        for (int dy = 0; dy < f; ++dy) {
          const double* src = view + (Eigen::Index(fy * s.stride + dy) * s.in_width + fx * s.stride) * c;
          std::copy(src, src + run, dst + dy * run);
        }
      }
      continue;
    }
    for (int dy = 0; dy < f; ++dy) {
      for (int dx = 0; dx < f; ++dx) {
        const Eigen::Index pos = Eigen::Index(fy * s.stride + dy) * s.in_width + fx * s.stride + dx;
        out.block(row0, Eigen::Index(dy * f + dx) * c, batch, c) = grid.block(pos * batch, 0, batch, c);
      }
    }
  }
}

// A view as float64 with the network's pixel scaling; throws Error on a wrong size or type.
cv::Mat ViewAsDouble(const cv::Mat& view, const HierarchyOptions& options, size_t index) {
  if (view.cols != options.input_width || view.rows != options.input_height || view.channels() != options.input_channels) {
    std::ostringstream msg;
    msg << "hierarchical SFA: view " << index << " is " << view.cols << "x" << view.rows << " with " << view.channels()
        << " channels, the network expects " << options.input_width << "x" << options.input_height << " with "
        << options.input_channels;
    throw Error(msg.str());
  }
  const int depth = view.depth();
  if (depth != CV_8U && depth != CV_32F && depth != CV_64F)
    throw Error("hierarchical SFA: view " + std::to_string(index) + " must be 8-bit or float");
  cv::Mat out;
  view.convertTo(out, CV_MAKETYPE(CV_64F, view.channels()), depth == CV_8U ? 1.0 / 255.0 : 1.0);
  return out;
}

nlohmann::json OptionsToJson(const HierarchyOptions& o) {
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : o.layers) {
    const auto& n = l.node;
    layers.push_back({{"field_size", l.field_size}, {"stride", l.stride},
                      {"node", {{"reduce_dim", n.reduce_dim}, {"output_dim", n.output_dim}, {"degree", n.degree},
                                {"noise_std", n.noise_std}, {"clip", n.clip}, {"rank_threshold", n.rank_threshold},
                                {"random_seed", n.random_seed}}}});
  }
  return {{"input_width", o.input_width}, {"input_height", o.input_height}, {"input_channels", o.input_channels},
          {"batch_size", o.batch_size}, {"threads", o.threads}, {"random_seed", o.random_seed}, {"layers", layers}};
}

HierarchyOptions OptionsFromJson(const ModelReader& r, const nlohmann::json& j) {
  HierarchyOptions o;
  o.input_width = r.Meta<int>(j, "input_width");
  o.input_height = r.Meta<int>(j, "input_height");
  o.input_channels = r.Meta<int>(j, "input_channels");
  o.batch_size = r.Meta<int>(j, "batch_size");
  o.threads = r.Meta<int>(j, "threads");
  o.random_seed = r.Meta<std::uint64_t>(j, "random_seed");
  o.layers.clear();
  for (const auto& jl : r.Meta<nlohmann::json>(j, "layers")) {
    LayerOptions l;
    l.field_size = r.Meta<int>(jl, "field_size");
    l.stride = r.Meta<int>(jl, "stride");
    const nlohmann::json jn = r.Meta<nlohmann::json>(jl, "node");
    l.node.reduce_dim = r.Meta<int>(jn, "reduce_dim");
    l.node.output_dim = r.Meta<int>(jn, "output_dim");
    l.node.degree = r.Meta<int>(jn, "degree");
    l.node.noise_std = r.Meta<double>(jn, "noise_std");
    l.node.clip = r.Meta<double>(jn, "clip");
    l.node.rank_threshold = r.Meta<double>(jn, "rank_threshold");
    l.node.random_seed = r.Meta<std::uint64_t>(jn, "random_seed");
    o.layers.push_back(l);
  }
  try {
    o.Check();
  } catch (const UsageError& e) {
    throw Error((r.dir() / "model.json").string() + ": network options: " + e.what());
  }
  return o;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
HierarchicalNetwork::HierarchicalNetwork(HierarchyOptions options, std::vector<SfaNode> nodes)
    : options_(std::move(options)), shapes_(LayerShapes(options_)), nodes_(std::move(nodes)) {
  SLOWMARK_CHECK(nodes_.size() <= shapes_.size()) << nodes_.size() << " nodes for " << shapes_.size() << " layers";
  for (size_t l = 0; l < nodes_.size(); ++l) {
    SLOWMARK_CHECK(nodes_[l].input_dim() == shapes_[l].input_dim() && nodes_[l].output_dim() == shapes_[l].out_channels)
        << "layer " << l << ": node " << nodes_[l].input_dim() << "->" << nodes_[l].output_dim() << " does not fit "
        << shapes_[l].input_dim() << "->" << shapes_[l].out_channels;
  }
}

int HierarchicalNetwork::output_dim() const {
  SLOWMARK_CHECK(!nodes_.empty()) << "untrained network";
  const LayerShape& top = shapes_[nodes_.size() - 1];
  return top.fields() * top.out_channels;
}

RowMatrix HierarchicalNetwork::PixelGrid(const std::vector<cv::Mat>& views) const {
  const int batch = int(views.size()), w = options_.input_width, h = options_.input_height, c = options_.input_channels;
  RowMatrix pixels(batch, Eigen::Index(w) * h * c);
  for (int b = 0; b < batch; ++b) {
    const cv::Mat view = ViewAsDouble(views[size_t(b)], options_, size_t(b));
    for (int y = 0; y < h; ++y) {
      const double* row = view.ptr<double>(y);
      std::copy(row, row + Eigen::Index(w) * c, pixels.row(b).data() + Eigen::Index(y) * w * c);
    }
  }
  return pixels;
}

RowMatrix HierarchicalNetwork::ExecuteLayer(int layer, const RowMatrix& grid, int batch, int threads) const {
  const LayerShape& s = shapes_.at(size_t(layer));
  const SfaNode& node = nodes_.at(size_t(layer));
  const bool pixels = layer == 0;
  SLOWMARK_CHECK(pixels ? grid.rows() == batch && grid.cols() == Eigen::Index(s.in_width) * s.in_height * s.in_channels
                        : grid.rows() == Eigen::Index(s.in_width) * s.in_height * batch && grid.cols() == s.in_channels)
      << "grid batch of layer " << layer << " has the wrong shape";
  const int fields = s.fields();
  const int per_task = std::max(1, kExecuteRows / batch);
  const int tasks = (fields + per_task - 1) / per_task;
  RowMatrix out(Eigen::Index(fields) * batch, s.out_channels);
  ParallelFor(tasks, threads > 0 ? threads : options_.threads, [&](int t) {
    const int first = t * per_task, count = std::min(per_task, fields - first);
    RowMatrix input;
    NodeScratch scratch;
    GatherFields(s, pixels, grid, batch, first, count, input);
    node.ApplyInto(input, out.middleRows(Eigen::Index(first) * batch, Eigen::Index(count) * batch), scratch);
  });
  return out;
}

RowMatrix HierarchicalNetwork::ExecuteLayers(const std::vector<cv::Mat>& views, int layers, int threads) const {
  SLOWMARK_CHECK(layers >= 0 && layers <= num_layers()) << "layers " << layers;
  RowMatrix grid = PixelGrid(views);
  for (int l = 0; l < layers; ++l) grid = ExecuteLayer(l, grid, int(views.size()), threads);
  return grid;
}

RowMatrix HierarchicalNetwork::Execute(const std::vector<cv::Mat>& views, int threads) const {
  const int dim = output_dim();
  RowMatrix out(Eigen::Index(views.size()), dim);
  const size_t step = size_t(options_.batch_size);
  for (size_t start = 0; start < views.size(); start += step) {
    const std::vector<cv::Mat> batch(views.begin() + long(start), views.begin() + long(std::min(views.size(), start + step)));
    const RowMatrix grid = ExecuteLayers(batch, num_layers(), threads);
    const int b_count = int(batch.size()), channels = shapes_[nodes_.size() - 1].out_channels;
    const int positions = dim / channels;
    for (int b = 0; b < b_count; ++b)
      for (int p = 0; p < positions; ++p)
        out.block(Eigen::Index(start) + b, Eigen::Index(p) * channels, 1, channels) = grid.row(Eigen::Index(p) * b_count + b);
  }
  return out;
}

RowMatrix HierarchicalNetwork::Execute(const ViewSource& source, int threads) const {
  RowMatrix out(source.size(), output_dim());
  Eigen::Index at = 0;
  source.ForEachBatch(options_.batch_size, [&](const std::vector<cv::Mat>& views, bool) {
    SLOWMARK_CHECK(at + Eigen::Index(views.size()) <= out.rows()) << "source delivered more views than size()";
    out.middleRows(at, Eigen::Index(views.size())) = Execute(views, threads);
    at += Eigen::Index(views.size());
  });
  SLOWMARK_CHECK(at == out.rows()) << "source delivered " << at << " views, size() said " << out.rows();
  return out;
}

nlohmann::json HierarchicalNetwork::Write(ModelWriter& writer, const std::string& prefix) const {
  nlohmann::json nodes = nlohmann::json::array();
  for (size_t l = 0; l < nodes_.size(); ++l)
    nodes.push_back(nodes_[l].Write(writer, prefix + "layer" + std::to_string(l) + "."));
  return {{"options", OptionsToJson(options_)}, {"nodes", nodes}};
}

HierarchicalNetwork HierarchicalNetwork::Read(const ModelReader& reader, const nlohmann::json& meta,
                                              const std::string& prefix) {
  HierarchyOptions options = OptionsFromJson(reader, reader.Meta<nlohmann::json>(meta, "options"));
  const nlohmann::json jnodes = reader.Meta<nlohmann::json>(meta, "nodes");
  if (!jnodes.is_array() || jnodes.size() != options.layers.size())
    throw Error((reader.dir() / "model.json").string() + ": field 'nodes': expected one node per layer");
  const std::vector<LayerShape> shapes = LayerShapes(options);
  std::vector<SfaNode> nodes;
  for (size_t l = 0; l < jnodes.size(); ++l) {
    nodes.push_back(SfaNode::Read(reader, jnodes[l], prefix + "layer" + std::to_string(l) + "."));
    if (nodes.back().input_dim() != shapes[l].input_dim() || nodes.back().output_dim() != shapes[l].out_channels)
      throw Error((reader.dir() / "model.json").string() + ": layer " + std::to_string(l) +
                  ": node shape does not fit the network");
  }
  return HierarchicalNetwork(std::move(options), std::move(nodes));
}

void HierarchicalNetwork::Save(const std::filesystem::path& dir) const {
  ModelWriter writer("sfa_hierarchy");
  writer.meta()["network"] = Write(writer, "net.");
  writer.Save(dir);
}

HierarchicalNetwork HierarchicalNetwork::Load(const std::filesystem::path& dir) {
  const ModelReader reader = ModelReader::Load(dir);
  reader.RequireType("sfa_hierarchy");
  return Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "network"), "net.");
}

// ---------------------------------------------------------------------------------------------
namespace {

// Moments of one stripe of fields for one SFA stage of a layer's node.
struct Stripe {
  int first = 0, count = 0;
  SfaMoments moments;
  RowMatrix previous;  // last stage input of each field in the previous batch (count × dim)
};

// Accumulates the stage input of one stripe for a batch.
void AccumulateStripe(Stripe& stripe, const RowMatrix& input, int batch, bool has_previous) {
  const Eigen::Index dim = input.cols();
  const int steps = batch - 1 + (has_previous ? 1 : 0);
  RowMatrix derivatives(Eigen::Index(stripe.count) * steps, dim);
  for (int i = 0; i < stripe.count; ++i) {
    const Eigen::Index row0 = Eigen::Index(i) * batch, out0 = Eigen::Index(i) * steps;
    Eigen::Index at = out0;
    if (has_previous) derivatives.row(at++) = input.row(row0) - stripe.previous.row(i);
    if (batch > 1)
      derivatives.middleRows(at, batch - 1) = input.middleRows(row0 + 1, batch - 1) - input.middleRows(row0, batch - 1);
  }
  stripe.moments.AddSamples(input);
  if (derivatives.rows() > 0) stripe.moments.AddDerivatives(derivatives);
  stripe.previous.resize(stripe.count, dim);
  for (int i = 0; i < stripe.count; ++i) stripe.previous.row(i) = input.row(Eigen::Index(i) * batch + batch - 1);
}

// Trains one SFA stage of layer `layer`. `expander` (if set) turns field inputs into the
// stage's input (reduction + expansion); noise_std > 0 adds training noise to it.
LinearSfa TrainStage(const ViewSource& source, const HierarchicalNetwork& below, int layer, const SfaNode* expander,
                     const LinearSfaOptions& stage, double noise_std, std::uint64_t seed, const std::string& label) {
  const HierarchyOptions& options = below.options();
  const LayerShape& shape = below.shapes()[size_t(layer)];
  const int dim = expander ? expander->expanded_dim() : shape.input_dim();
  const int fields = shape.fields();
  const int stripes = std::min(fields, kTrainStripes);
  std::vector<Stripe> state(static_cast<size_t>(stripes));
  for (int k = 0; k < stripes; ++k) {
    state[size_t(k)].first = int(long(fields) * k / stripes);
    state[size_t(k)].count = int(long(fields) * (k + 1) / stripes) - state[size_t(k)].first;
    state[size_t(k)].moments = SfaMoments(dim);
  }
  ProgressOptions progress_options = DefaultProgressOptions();
  Progress progress(label, source.size(), progress_options);
  bool has_previous = false;
  std::uint64_t sample = 0;
  source.ForEachBatch(options.batch_size, [&](const std::vector<cv::Mat>& views, bool ends) {
    const int batch = int(views.size());
    const RowMatrix grid = below.ExecuteLayers(views, layer, options.threads);
    ParallelFor(stripes, options.threads, [&](int k) {
      Stripe& stripe = state[size_t(k)];
      RowMatrix input, expanded;
      NodeScratch scratch;
      GatherFields(shape, layer == 0, grid, batch, stripe.first, stripe.count, input);
      if (expander) {
        expander->ExpandInto(input, expanded, scratch);
        for (int i = 0; i < stripe.count; ++i)
          AddTrainingNoise(expanded.middleRows(Eigen::Index(i) * batch, batch), noise_std, seed,
                           std::uint64_t(stripe.first + i), sample);
        input.swap(expanded);
      }
      AccumulateStripe(stripe, input, batch, has_previous);
    });
    has_previous = !ends;
    sample += std::uint64_t(batch);
    progress.Advance(batch);
  });
  progress.Finish();
  SfaMoments total(dim);
  for (const auto& stripe : state) total.Merge(stripe.moments);
  return SolveSfa(total, stage, label);
}

}  // namespace

namespace {

// Trains the node of layer l (options of `node`) on the outputs of the trained layers
// `nodes` below it: a linear SFA reduction (when node.reduce_dim > 0), then the slow SFA of its
// polynomial expansion, each from its own pass over the views.
SfaNode TrainLayerNode(const ViewSource& source, const HierarchyOptions& options, const std::vector<SfaNode>& nodes,
                       int l, const SfaNodeOptions& node) {
  const HierarchicalNetwork below(options, nodes);
  const int layers = int(options.layers.size());
  const std::string name = "SFA layer " + std::to_string(l + 1) + "/" + std::to_string(layers);
  const std::uint64_t seed = node.random_seed ^ (options.random_seed * 0x9e3779b97f4a7c15ull + std::uint64_t(l));
  LinearSfaOptions stage;
  stage.rank_threshold = node.rank_threshold;
  std::optional<LinearSfa> reduce;
  if (node.reduce_dim > 0) {
    stage.output_dim = node.reduce_dim;
    reduce = TrainStage(source, below, l, nullptr, stage, 0.0, seed, name + " (reduce)");
  }
  const int expanded_dim = ExpandedDim(reduce ? reduce->output_dim() : below.shapes()[size_t(l)].input_dim(), node.degree);
  const SfaNode expander(reduce, node.degree,
                         LinearSfa(Eigen::VectorXd::Zero(expanded_dim), Eigen::MatrixXd::Identity(expanded_dim, expanded_dim),
                                   Eigen::VectorXd::Zero(expanded_dim), 0),
                         0.0);
  stage.output_dim = node.output_dim;
  LinearSfa slow = TrainStage(source, below, l, &expander, stage, node.noise_std, seed, name + " (expanded)");
  return SfaNode(std::move(reduce), node.degree, std::move(slow), node.clip);
}

}  // namespace

HierarchicalNetwork TrainHierarchy(const ViewSource& source, const HierarchyOptions& options) {
  return TrainHierarchyTops(source, options, {options.layers.back().node}).front();
}

std::vector<HierarchicalNetwork> TrainHierarchyTops(const ViewSource& source, const HierarchyOptions& options,
                                                    const std::vector<SfaNodeOptions>& tops) {
  options.Check();
  if (tops.empty()) throw UsageError("hierarchical SFA: no top layer to train");
  for (const SfaNodeOptions& top : tops) top.Check();
  if (source.size() < 2) throw Error("hierarchical SFA: need at least 2 views, got " + std::to_string(source.size()));
  std::vector<SfaNode> nodes;
  const int layers = int(options.layers.size());
  for (int l = 0; l + 1 < layers; ++l)
    nodes.push_back(TrainLayerNode(source, options, nodes, l, options.layers[size_t(l)].node));
  std::vector<HierarchicalNetwork> out;
  for (const SfaNodeOptions& top : tops) {
    HierarchyOptions o = options;
    o.layers.back().node = top;
    std::vector<SfaNode> all = nodes;
    all.push_back(TrainLayerNode(source, o, nodes, layers - 1, top));
    out.emplace_back(o, std::move(all));
  }
  return out;
}

}  // namespace slowmark::sfa
