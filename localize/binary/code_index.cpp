#include "localize/binary/code_index.h"

#include <algorithm>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {
namespace {

// Appends every mask of `bits` bits with exactly `weight` ones, lowest positions first.
void AppendMasks(int bits, int weight, int first, Code partial, std::vector<Code>* out) {
  if (weight == 0) {
    out->push_back(partial);
    return;
  }
  for (int b = first; b <= bits - weight; ++b)
    AppendMasks(bits, weight - 1, b + 1, partial | (Code(1) << b), out);
}

}  // namespace

FlipMaskTable::FlipMaskTable(int bits, int max_radius) : bits_(bits), max_radius_(max_radius) {
  CheckOption(bits >= 1 && bits <= kMaxBits, "FlipMaskTable", "bits", "must be in 1..64", bits);
  CheckOption(max_radius >= 0 && max_radius <= std::min(bits, 6), "FlipMaskTable", "max_radius",
              "must be in 0..min(bits, 6)", max_radius);
  for (int w = 0; w <= max_radius; ++w) {
    AppendMasks(bits, w, 0, 0, &masks_);
    ends_.push_back(masks_.size());
  }
}

void CodeIndexOptions::Check() const {
  CheckOption(bits >= 1 && bits <= kMaxBits, "CodeIndexOptions", "bits", "must be in 1..64", bits);
  CheckOption(table_bytes >= 4 && table_bytes <= (4L << 30), "CodeIndexOptions", "table_bytes",
              "must be in 4 B .. 4 GB", table_bytes);
}

CodeIndex::CodeIndex(const CodeIndexOptions& options) : options_(options) {
  options_.Check();
  bins_u_ = uint64_t(options_.table_bytes / 4);
  pow2_ = (bins_u_ & (bins_u_ - 1)) == 0;
  head_.assign(size_t(bins_u_), -1);
}

void CodeIndex::Insert(Code code, int id) {
  SLOWMARK_CHECK((code & ~LowMask(options_.bits)) == 0) << "code has bits above K";
  SLOWMARK_CHECK(codes_.size() < size_t(INT32_MAX)) << "code index full";
  const long a = Address(code);
  next_.push_back(head_[size_t(a)]);
  head_[size_t(a)] = int32_t(codes_.size());
  codes_.push_back(code);
  ids_.push_back(id);
}

void CodeIndex::Lookup(Code query, int radius, const FlipMaskTable& masks,
                       std::vector<int>* ids) const {
  SLOWMARK_CHECK(masks.bits() == options_.bits && radius >= 0 && radius <= masks.max_radius())
      << "flip-mask table does not match the index";
  const size_t n = masks.CountUpTo(radius);
  const Code* m = masks.masks().data();
  for (size_t i = 0; i < n; ++i) {
    const Code target = query ^ m[i];
    const size_t before = ids->size();
    for (int32_t e = head_[size_t(Address(target))]; e >= 0; e = next_[size_t(e)])
      if (codes_[size_t(e)] == target) ids->push_back(ids_[size_t(e)]);
    // Chains are newest first; restore insertion order among equal codes.
    std::reverse(ids->begin() + long(before), ids->end());
  }
}

std::vector<int> CodeIndex::Lookup(Code query, int radius, const FlipMaskTable& masks) const {
  std::vector<int> ids;
  Lookup(query, radius, masks, &ids);
  return ids;
}

long CodeIndex::MemoryBytes() const {
  return long(head_.size() * sizeof(int32_t)) +
         long(codes_.size() * (sizeof(Code) + 2 * sizeof(int32_t)));
}

void CodeIndex::Write(ModelWriter& w, const std::string& prefix) const {
  w.meta()[prefix] = {{"bits", options_.bits}, {"table_bytes", options_.table_bytes},
                      {"entries", codes_.size()}};
  w.Put(prefix + ".codes", CodesToMatrix(codes_));
  Eigen::MatrixXd ids(long(ids_.size()), 1);
  for (size_t i = 0; i < ids_.size(); ++i) ids(long(i), 0) = ids_[i];
  w.Put(prefix + ".ids", ids);
}

CodeIndex CodeIndex::Read(const ModelReader& r, const std::string& prefix) {
  const auto m = r.Meta<nlohmann::json>(r.meta(), prefix);
  CodeIndexOptions o;
  o.bits = r.Meta<int>(m, "bits");
  o.table_bytes = r.Meta<long>(m, "table_bytes");
  const auto n = r.Meta<long>(m, "entries");
  CodeIndex index(o);
  const std::vector<Code> codes =
      MatrixToCodes(r.Get(prefix + ".codes", n, 2), (r.dir() / "arrays.bin").string());
  const Eigen::MatrixXd& ids = r.Get(prefix + ".ids", n, 1);
  for (long i = 0; i < n; ++i) {
    if ((codes[size_t(i)] & ~LowMask(o.bits)) != 0 || ids(i, 0) != double(int32_t(ids(i, 0))))
      throw Error((r.dir() / "arrays.bin").string() + ": " + prefix + ": bad entry " +
                  std::to_string(i));
    index.Insert(codes[size_t(i)], int(ids(i, 0)));
  }
  return index;
}

std::vector<int> LinearScan(const std::vector<Code>& codes, Code query, int radius) {
  std::vector<int> hits;
  for (size_t i = 0; i < codes.size(); ++i)
    if (HammingDistance(codes[i], query) <= radius) hits.push_back(int(i));
  return hits;
}

std::vector<int> IterativeSample(const std::vector<Code>& codes, Code query, int radius,
                                 int max_hits, long max_trials, FastRandom& random) {
  std::vector<int> hits;
  if (codes.empty()) return hits;
  const uint32_t n = uint32_t(codes.size());
  for (long t = 0; t < max_trials && int(hits.size()) < max_hits; ++t) {
    const uint32_t i = random.Below(n);
    if (HammingDistance(codes[i], query) <= radius) hits.push_back(int(i));
  }
  return hits;
}

}  // namespace slowmark::binary
