#include "localize/zones/word_index.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/flann/dist.h>
#include <opencv2/flann/kdtree_index.h>
#include <utility>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::zones {
namespace {

// Relative slack of the pruning tests (float rounding of the distances): a subtree is skipped
// only when it is farther than τ by more than this share of the distances involved.
constexpr float kSlack = 1e-4f;

std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FLANN's result set for one nearest word within a bound (squared units): it starts at the
// bound, so the k-d search prunes every branch beyond it from the first descent.
class WithinBound : public cvflann::ResultSet<float> {
 public:
  explicit WithinBound(float bound) : bound_(bound) {}
  bool full() const override { return true; }
  void addPoint(float dist, int index) override {
    if (dist < bound_ || (dist == bound_ && (index_ < 0 || index < index_))) {
      bound_ = dist;
      index_ = index;
    }
  }
  float worstDist() const override { return bound_; }
  int index() const { return index_; }

 private:
  float bound_;
  int index_ = -1;
};

}  // namespace

void WordSearchOptions::Check() const {
  const char* o = "WordSearchOptions";
  CheckOption(forest_trees >= 0 && forest_trees <= 16, o, "forest_trees", "must be in 0..16", forest_trees);
  CheckOption(checks >= 1 && checks <= 1000000, o, "checks", "must be in 1..1000000", checks);
}

// The forest over words 0 .. count-1: its own copy of them (FLANN keeps a pointer) and the
// k-d trees for the index's metric (FLANN's L2 and ChiSquareDistance are the squared forms).
struct WordIndex::Forest {
  std::vector<float> points;
  std::unique_ptr<cvflann::KDTreeIndex<cvflann::L2<float>>> l2;
  std::unique_ptr<cvflann::KDTreeIndex<cvflann::ChiSquareDistance<float>>> chi;
};

WordIndex::WordIndex(int dims, Metric metric, const WordSearchOptions& search)
    : dims_(dims), metric_(metric), search_(search) {
  SLOWMARK_CHECK(dims >= 1) << "WordIndex needs at least one dimension";
  search_.Check();
}

int WordIndex::ForestSize(int n) {
  int forest = 0;
  for (;;) {
    const long next = long(forest) + std::max(kForestBuffer, forest / kForestGrowth);
    if (next > n) return forest;
    forest = int(next);
  }
}

void WordIndex::RebuildForest(int count) {
  auto forest = std::make_shared<Forest>();
  forest->points.assign(words_.begin(), words_.begin() + long(count) * dims_);
  const cvflann::Matrix<float> data(forest->points.data(), size_t(count), size_t(dims_));
  const cvflann::KDTreeIndexParams params(search_.forest_trees);
  // FLANN draws its random split choices from OpenCV's thread-local RNG: a fixed seed (restored
  // afterwards) makes the trees, and so the answers, the same on every run.
  const cv::RNG saved = cv::theRNG();
  cv::theRNG() = cv::RNG(0x5EEDull ^ std::uint64_t(count));
  if (metric_ == Metric::kL2) {
    forest->l2 = std::make_unique<cvflann::KDTreeIndex<cvflann::L2<float>>>(data, params);
    forest->l2->buildIndex();
  } else {
    forest->chi = std::make_unique<cvflann::KDTreeIndex<cvflann::ChiSquareDistance<float>>>(data, params);
    forest->chi->buildIndex();
  }
  cv::theRNG() = saved;
  forest_ = std::move(forest);
  buffer_first_ = count;
}

void WordIndex::ForestSearch(const float* query, Best* best) const {
  if (!forest_) return;
  WithinBound result(best->squared);
  const cvflann::SearchParams params(search_.checks);
  if (forest_->l2) forest_->l2->findNeighbors(result, query, params);
  else forest_->chi->findNeighbors(result, query, params);
  if (result.index() < 0) return;
  // FLANN sums in another order: the answer is judged with this index's own distance.
  const int id = result.index();
  const float s = SquaredDistance(metric_, query, word(id), dims_);
  if (s < best->squared || (s == best->squared && (best->id < 0 || id < best->id))) {
    best->squared = s;
    best->tau = std::sqrt(s);
    best->id = id;
  }
}

int WordIndex::Add(const float* values) {
  SLOWMARK_CHECK(ids_in_order_ < 2147483647L) << "too many words";
  words_.insert(words_.end(), values, values + dims_);
  ++ids_in_order_;
  if (search_.forest_trees > 0) {
    if (size() - buffer_first_ >= std::max(kForestBuffer, buffer_first_ / kForestGrowth)) RebuildForest(size());
    return size() - 1;
  }
  if (size() - buffer_first_ >= kBufferWords) {
    Tree tree;
    tree.first_id = buffer_first_;
    tree.count = size() - buffer_first_;
    Rebuild(&tree);
    trees_.push_back(std::move(tree));
    buffer_first_ = size();
    MergeTrees();
  }
  return size() - 1;
}

void WordIndex::AddAll(const float* values, int n) {
  SLOWMARK_CHECK(n >= 0 && ids_in_order_ + n < 2147483647L) << "too many words";
  words_.insert(words_.end(), values, values + size_t(n) * size_t(dims_));
  ids_in_order_ += n;
  trees_.clear();
  forest_.reset();
  buffer_first_ = 0;
  if (search_.forest_trees > 0) {
    // The forest and buffer that adding the words one by one would have left: the same answers.
    if (ForestSize(size()) > 0) RebuildForest(ForestSize(size()));
    return;
  }
  if (size() < kBufferWords) return;
  Tree tree;
  tree.first_id = 0;
  tree.count = size();
  Rebuild(&tree);
  trees_.push_back(std::move(tree));
  buffer_first_ = size();
}

void WordIndex::MergeTrees() {
  while (trees_.size() >= 2 && trees_[trees_.size() - 2].count <= trees_.back().count) {
    Tree merged;
    merged.first_id = trees_[trees_.size() - 2].first_id;
    merged.count = trees_[trees_.size() - 2].count + trees_.back().count;
    trees_.pop_back();
    trees_.pop_back();
    Rebuild(&merged);
    trees_.push_back(std::move(merged));
  }
}

void WordIndex::Rebuild(Tree* tree) const {
  const size_t n = size_t(tree->count);
  tree->ids.resize(n);
  for (size_t i = 0; i < n; ++i) tree->ids[i] = tree->first_id + int(i);
  tree->mu.assign(n, 0.f);
  tree->reach.assign(n, 0.f);
  tree->split.assign(n, 0);
  std::vector<float> scratch(n);
  std::uint64_t rng = 0x5EEDull ^ (std::uint64_t(tree->first_id) << 32) ^ std::uint64_t(tree->count);
  BuildNode(tree, 0, int(n), &scratch, &rng);
  tree->points.resize(n * size_t(dims_));
  for (size_t i = 0; i < n; ++i)
    std::copy(word(tree->ids[i]), word(tree->ids[i]) + dims_, tree->points.begin() + long(i) * dims_);
}

void WordIndex::BuildNode(Tree* tree, int lo, int hi, std::vector<float>* scratch, std::uint64_t* rng) const {
  if (hi - lo <= kLeafWords) return;
  std::vector<int>& ids = tree->ids;
  std::swap(ids[size_t(lo)], ids[size_t(lo) + SplitMix64(rng) % size_t(hi - lo)]);
  const float* vantage = word(ids[size_t(lo)]);
  float reach = 0;
  for (int i = lo + 1; i < hi; ++i) {
    (*scratch)[size_t(i)] = MetricDistance(metric_, vantage, word(ids[size_t(i)]), dims_);
    reach = std::max(reach, (*scratch)[size_t(i)]);
  }
  // Median split of (lo, hi) by distance to the vantage: ids and their distances move together.
  std::vector<std::pair<float, int>> order(size_t(hi - lo - 1));
  for (int i = lo + 1; i < hi; ++i) order[size_t(i - lo - 1)] = {(*scratch)[size_t(i)], ids[size_t(i)]};
  const int mid = lo + 1 + (hi - lo - 1) / 2;
  std::nth_element(order.begin(), order.begin() + (mid - lo - 1), order.end());
  for (int i = lo + 1; i < hi; ++i) ids[size_t(i)] = order[size_t(i - lo - 1)].second;
  tree->mu[size_t(lo)] = order[size_t(mid - lo - 1)].first;
  tree->reach[size_t(lo)] = reach;
  tree->split[size_t(lo)] = mid;
  BuildNode(tree, lo + 1, mid, scratch, rng);
  BuildNode(tree, mid, hi, scratch, rng);
}

void WordIndex::Offer(const float* point, int id, const float* query, Best* best) const {
  const float s = BoundedSquaredDistance(metric_, query, point, dims_, best->squared);
  if (s < best->squared || (s == best->squared && (best->id < 0 || id < best->id))) {
    best->squared = s;
    best->tau = std::sqrt(s);
    best->id = id;
  }
}

void WordIndex::SearchNode(const Tree& tree, int lo, int hi, const float* query, Best* best) const {
  const float* points = tree.points.data();
  if (hi - lo <= kLeafWords) {
    for (int p = lo; p < hi; ++p) Offer(points + size_t(p) * size_t(dims_), tree.ids[size_t(p)], query, best);
    return;
  }
  const float s = SquaredDistance(metric_, query, points + size_t(lo) * size_t(dims_), dims_);
  const int vantage_id = tree.ids[size_t(lo)];
  if (s < best->squared || (s == best->squared && (best->id < 0 || vantage_id < best->id))) {
    best->squared = s;
    best->tau = std::sqrt(s);
    best->id = vantage_id;
  }
  const float d = std::sqrt(s);
  const float mu = tree.mu[size_t(lo)];
  const int mid = tree.split[size_t(lo)];
  if (d - best->tau > tree.reach[size_t(lo)] * (1 + kSlack) + kSlack * d) return;  // all farther than τ
  if (d < mu) {
    SearchNode(tree, lo + 1, mid, query, best);
    if (d + best->tau >= mu * (1 - kSlack) - kSlack * d) SearchNode(tree, mid, hi, query, best);
  } else {
    SearchNode(tree, mid, hi, query, best);
    if (d - best->tau <= mu * (1 + kSlack) + kSlack * d) SearchNode(tree, lo + 1, mid, query, best);
  }
}

NearestWord WordIndex::Nearest(const float* query, float radius) const {
  Best best{radius * radius, radius, -1};
  for (int id = buffer_first_; id < size(); ++id) Offer(word(id), id, query, &best);
  for (const Tree& tree : trees_) SearchNode(tree, 0, tree.count, query, &best);
  ForestSearch(query, &best);
  return best.id < 0 ? NearestWord{} : NearestWord{best.id, best.tau};
}

NearestWord WordIndex::NearestLinear(const float* query, float radius) const {
  Best best{radius * radius, radius, -1};
  for (int id = 0; id < size(); ++id) Offer(word(id), id, query, &best);
  return best.id < 0 ? NearestWord{} : NearestWord{best.id, best.tau};
}

}  // namespace slowmark::zones
