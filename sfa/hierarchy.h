// Hierarchical SFA networks over 2D views (ICIAP §3.3: "a four-layer hierarchical SFA
// network", after Franzius et al. 2007 and Metka et al.; MDP's hinet layers with
// Rectangular2dSwitchboard + CloneLayer are the reference semantics).
//
// A network is a stack of layers. Layer l sees a grid of input nodes (layer 1: the pixels of
// the view, each with 1 grey or 3 colour channels) and covers it with square receptive fields
// of field_size × field_size nodes placed every `stride` nodes; the fields must cover the grid
// exactly ((grid − field_size) divisible by stride). Every field of a layer is processed by
// the same SFA node (shared weights), whose input is the field's nodes concatenated in
// row-major order (dy, dx, channel). The layer's output is again a grid: one node per field,
// with the node's output_dim channels. The default network (DefaultLayers) ends in a single
// node, so a view maps to one vector of slow features, slowest first.
//
// Training is layer by layer and streaming: to train layer l, the views are replayed from a
// ViewSource, run through the trained layers below, and the covariances of layer l's node are
// accumulated batch by batch (two passes per layer, one per SFA stage of the node). Memory
// does not grow with the number of views. Each field of a view sequence is one time series
// for the shared node: derivatives are taken between consecutive views of a sequence at the
// same field, never across sequences or fields (as MDP's CloneLayer trains its node).
// Execution is batched and multi-threaded; work is split into stripes of fields that do not
// depend on the thread count, so results are identical for any number of threads.
// Pixel values: 8-bit views are scaled to [0, 1]; float views are used as they are.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "core/view_size.h"
#include "sfa/sfa_node.h"

namespace slowmark::sfa {

struct LayerOptions {
  int field_size = 10;   // receptive field side, in nodes of the grid below (pixels in layer 1); max 1024
  int stride = 5;        // distance between neighbouring fields, same unit (1..field_size)
  SfaNodeOptions node;   // the shared node of the layer
  void Check() const;
};

// The default 4-layer network for 120 × 120 views (docs/sfa.md explains the choice):
//   layer 1: 10×10 px fields, stride 5 → 23×23 nodes; node 100·c → SFA 16 → quad 152 → SFA 16
//   layer 2: 5×5 fields, stride 2  → 10×10 nodes; node 400 → SFA 24 → quad 324 → SFA 24
//   layer 3: 4×4 fields, stride 2  → 4×4 nodes;   node 384 → SFA 32 → quad 560 → SFA 32
//   layer 4: 4×4 field (all)       → 1 node;      node 512 → SFA 32 → quad 560 → SFA 16
// every node with training noise kDefaultNodeNoise and clipping at ±4 output standard deviations.
// This is the network `slowmark map` trains per landmark.
std::vector<LayerOptions> DefaultLayers();
// Training noise (standard deviation, in units of the node's whitened inputs) on every expansion
// of the default network: 0.01 fits the landmark views better than 0.05 (docs/results/sfa_tuning.md).
inline constexpr double kDefaultNodeNoise = 0.01;

struct HierarchyOptions {
  int input_width = kViewSide;    // view width, pixels (max 4096)
  int input_height = kViewSide;   // view height, pixels (max 4096)
  int input_channels = 1;   // 1 (grey) or 3 (colour, BGR)
  std::vector<LayerOptions> layers = DefaultLayers();  // bottom to top
  int batch_size = 50;      // views per batch in training and execution (>= 1); max 100000
  int threads = 0;          // worker threads (0 = all hardware threads); max 1024
  std::uint64_t random_seed = 1;  // seed of the training noise (combined with the layer index)
  void Check() const;       // also checks that every layer covers its grid exactly
};

// The grid a layer reads and the grid it writes, in nodes.
struct LayerShape {
  int in_width, in_height, in_channels;    // input grid and channels per node
  int out_width, out_height, out_channels; // output grid and channels per node
  int field_size, stride;
  int input_dim() const { return field_size * field_size * in_channels; }
  int fields() const { return out_width * out_height; }
};
// Shapes of every layer for the options (throws UsageError if they do not fit).
std::vector<LayerShape> LayerShapes(const HierarchyOptions& options);

// A replayable source of view sequences (e.g. one landmark's views along each recording).
// ForEachBatch must deliver the same views in the same order on every call.
class ViewSource {
 public:
  virtual ~ViewSource() = default;
  virtual long size() const = 0;  // total number of views
  // Calls sink(views, sequence_ends) with 1..max_batch consecutive views of one sequence;
  // sequence_ends is true on a sequence's last batch.
  virtual void ForEachBatch(int max_batch,
                            const std::function<void(const std::vector<cv::Mat>& views, bool sequence_ends)>& sink) const = 0;
};

// Sequences of views held in memory (the views are shared, not copied: cv::Mat headers).
class InMemoryViews : public ViewSource {
 public:
  explicit InMemoryViews(std::vector<std::vector<cv::Mat>> sequences);
  long size() const override;
  void ForEachBatch(int max_batch,
                    const std::function<void(const std::vector<cv::Mat>&, bool)>& sink) const override;

 private:
  std::vector<std::vector<cv::Mat>> sequences_;
};

class HierarchicalNetwork {
 public:
  HierarchicalNetwork() = default;
  HierarchicalNetwork(HierarchyOptions options, std::vector<SfaNode> nodes);

  const HierarchyOptions& options() const { return options_; }
  const std::vector<LayerShape>& shapes() const { return shapes_; }
  int num_layers() const { return int(nodes_.size()); }
  const SfaNode& node(int layer) const { return nodes_.at(size_t(layer)); }
  // Features per view: top grid nodes × top channels (= top node's output_dim by default).
  int output_dim() const;

  // Runs the network on views (each input_height × input_width × input_channels, 8-bit or
  // float); returns one row of features per view. threads <= 0: options().threads.
  RowMatrix Execute(const std::vector<cv::Mat>& views, int threads = 0) const;
  // Runs every view of a source, in order, one row per view.
  RowMatrix Execute(const ViewSource& source, int threads = 0) const;

  nlohmann::json Write(ModelWriter& writer, const std::string& prefix) const;
  static HierarchicalNetwork Read(const ModelReader& reader, const nlohmann::json& meta, const std::string& prefix);
  void Save(const std::filesystem::path& dir) const;  // model type "sfa_hierarchy"
  static HierarchicalNetwork Load(const std::filesystem::path& dir);

  // Internal stages, public for the trainer: the pixel batch of views and one layer's
  // execution. The pixel batch is views × (height · width · channels), row-major pixels with
  // channels innermost; a grid batch (the output of a layer) is (nodes · batch) × channels
  // with row = node · batch + view. ExecuteLayers(views, 0) returns the pixel batch.
  RowMatrix PixelGrid(const std::vector<cv::Mat>& views) const;
  RowMatrix ExecuteLayer(int layer, const RowMatrix& grid, int batch, int threads) const;
  // Runs layers [0, layers) on a batch of views, returning the grid batch.
  RowMatrix ExecuteLayers(const std::vector<cv::Mat>& views, int layers, int threads) const;

 private:
  HierarchyOptions options_;
  std::vector<LayerShape> shapes_;
  std::vector<SfaNode> nodes_;
};

// Trains every layer from the views of `source` (bottom to top, streaming, see above).
// Throws Error on views of the wrong size or type, too few views, or degenerate data.
HierarchicalNetwork TrainHierarchy(const ViewSource& source, const HierarchyOptions& options);

// Trains the layers below the top once and, on them, one top layer per entry of `tops` (each
// replacing options.layers.back().node; the network's options say which): networks that share
// every layer but the top one, for a choice on held-out data (localize/landmark_sfa.h chooses
// the top layer's expansion degree this way). Each network is the one TrainHierarchy gives for
// its options. Throws UsageError for an empty or invalid `tops`.
std::vector<HierarchicalNetwork> TrainHierarchyTops(const ViewSource& source, const HierarchyOptions& options,
                                                    const std::vector<SfaNodeOptions>& tops);

}  // namespace slowmark::sfa
