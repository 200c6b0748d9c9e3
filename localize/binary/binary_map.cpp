#include "localize/binary/binary_map.h"

#include <cmath>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::binary {
namespace {

constexpr int kMaxRetrievalRadius = 3;

void CheckInputs(const std::vector<Code>& codes, const std::vector<Eigen::Vector2d>& positions,
                 const BinaryMapOptions& options) {
  options.Check();
  if (codes.empty() || codes.size() != positions.size())
    throw Error("BinaryMap: need one position per code and at least one code");
  for (size_t i = 0; i < codes.size(); ++i) {
    if ((codes[i] & ~LowMask(options.bits)) != 0)
      throw Error("BinaryMap: code " + std::to_string(i) + " has bits above K");
    if (!positions[i].allFinite())
      throw Error("BinaryMap: position " + std::to_string(i) + " is not finite");
  }
}

}  // namespace

void BinaryMapOptions::Check() const {
  const char* o = "BinaryMapOptions";
  CheckOption(bits >= 1 && bits <= kMaxBits, o, "bits", "must be in 1..64", bits);
  CheckOption(cell_size > 0 && std::isfinite(cell_size), o, "cell_size", "must be > 0", cell_size);
  CheckOption(cell_margin >= 0 && std::isfinite(cell_margin), o, "cell_margin", "must be >= 0",
              cell_margin);
  CheckOption(table_bytes >= 4, o, "table_bytes", "must be >= 4", table_bytes);
  CheckOption(lsh_tables >= 0 && (lsh_tables == 0 || bits % lsh_tables == 0), o, "lsh_tables",
              "must be 0 or divide bits", lsh_tables);
}

Code CompressBits(Code code, Code mask) {
  Code out = 0;
  int at = 0;
  for (Code m = mask; m != 0; m &= m - 1) {
    const int b = __builtin_ctzll(m);
    out |= ((code >> b) & 1) << at++;
  }
  return out;
}

std::vector<double> LikelihoodTable(double c_l, int active_bits) {
  SLOWMARK_CHECK(active_bits >= 1 && c_l > 0) << "likelihood table";
  std::vector<double> table(size_t(active_bits) + 1);
  for (int m = 0; m <= active_bits; ++m) table[size_t(m)] = std::pow(c_l, double(m) / active_bits);
  return table;
}

BinaryMap BinaryMap::FromLocations(const std::vector<Code>& codes,
                                   const std::vector<Eigen::Vector2d>& positions,
                                   const BinaryMapOptions& options) {
  CheckInputs(codes, positions, options);
  BinaryMap map;
  map.kind_ = Kind::kLocations;
  map.options_ = options;
  map.codes_ = codes;
  map.positions_ = positions;
  map.known_.assign(codes.size(), 1);
  double length = 0;
  for (size_t i = 1; i < positions.size(); ++i) length += (positions[i] - positions[i - 1]).norm();
  map.id_spacing_ = positions.size() > 1 ? length / double(positions.size() - 1) : 1.0;
  if (map.id_spacing_ <= 0) map.id_spacing_ = 1.0;
  map.SetActiveMask(LowMask(options.bits));
  return map;
}

BinaryMap BinaryMap::FromCells(const std::vector<Code>& codes,
                               const std::vector<Eigen::Vector2d>& positions,
                               const BinaryMapOptions& options) {
  CheckInputs(codes, positions, options);
  BinaryMap map;
  map.kind_ = Kind::kCells;
  map.options_ = options;
  Eigen::Vector2d lo = positions[0], hi = positions[0];
  for (const auto& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double s = options.cell_size;
  map.origin_ = lo - Eigen::Vector2d::Constant(options.cell_margin);
  map.grid_cols_ = long(std::ceil((hi.x() - map.origin_.x() + options.cell_margin) / s)) + 1;
  map.grid_rows_ = long(std::ceil((hi.y() - map.origin_.y() + options.cell_margin) / s)) + 1;
  if (map.grid_cols_ * map.grid_rows_ > 50'000'000L)
    throw Error("BinaryMap: the cell grid would exceed 5e7 cells (raise cell_size)");
  const size_t n = size_t(map.grid_cols_ * map.grid_rows_);
  std::vector<int> count(n, 0);
  std::vector<std::vector<int>> ones(n);
  for (size_t i = 0; i < codes.size(); ++i) {
    const long c = map.CellAt(positions[i].x(), positions[i].y());
    SLOWMARK_CHECK(c >= 0) << "mapped position outside its own grid";
    auto& o = ones[size_t(c)];
    if (o.empty()) o.assign(size_t(options.bits), 0);
    for (int b = 0; b < options.bits; ++b) o[size_t(b)] += int((codes[i] >> b) & 1);
    ++count[size_t(c)];
  }
  map.codes_.assign(n, 0);
  map.known_.assign(n, 0);
  map.positions_.resize(n);
  for (size_t c = 0; c < n; ++c) {
    map.positions_[c] = map.origin_ + s * Eigen::Vector2d(double(long(c) % map.grid_cols_) + 0.5,
                                                          double(long(c) / map.grid_cols_) + 0.5);
    if (count[c] == 0) continue;
    map.known_[c] = 1;
    for (int b = 0; b < options.bits; ++b)
      if (2 * ones[c][size_t(b)] >= count[c]) map.codes_[c] |= Code(1) << b;  // majority
  }
  map.SetActiveMask(LowMask(options.bits));
  return map;
}

void BinaryMap::SetActiveMask(Code mask) {
  mask &= LowMask(options_.bits);
  if (mask == 0) throw UsageError("BinaryMap: at least one binary map must stay active");
  if (options_.lsh_tables > 0 && mask != LowMask(options_.bits))
    throw UsageError("BinaryMap: bit removal is for semantic-hashing maps, not LSH");
  active_mask_ = mask;
  BuildIndex();
}

void BinaryMap::BuildIndex() {
  known_list_.clear();
  for (size_t p = 0; p < codes_.size(); ++p)
    if (known_[p]) known_list_.push_back(p);
  table_masks_.clear();
  indexes_.clear();
  flip_masks_.clear();
  const int tables = options_.lsh_tables > 0 ? options_.lsh_tables : 1;
  const int per_table = options_.lsh_tables > 0 ? options_.bits / tables : active_bits();
  for (int t = 0; t < tables; ++t) {
    const Code m = options_.lsh_tables > 0 ? LowMask(per_table) << (t * per_table) : active_mask_;
    CodeIndexOptions io;
    io.bits = per_table;
    io.table_bytes = options_.table_bytes;
    auto index = std::make_shared<CodeIndex>(io);
    for (size_t p : known_list_) index->Insert(CompressBits(codes_[p], m), int(p));
    table_masks_.push_back(m);
    indexes_.push_back(index);
    flip_masks_.push_back(std::make_shared<FlipMaskTable>(
        per_table, options_.lsh_tables > 0 ? 0 : std::min(per_table, kMaxRetrievalRadius)));
  }
}

void BinaryMap::Retrieve(Code query, int max_radius, size_t min_hits,
                         std::vector<int>* places) const {
  const size_t start = places->size();
  if (options_.lsh_tables > 0) {
    for (size_t t = 0; t < indexes_.size(); ++t)
      indexes_[t]->Lookup(CompressBits(query, table_masks_[t]), 0, *flip_masks_[t], places);
    return;
  }
  const Code q = CompressBits(query, active_mask_);
  const int r_max = std::min(max_radius, flip_masks_[0]->max_radius());
  for (int r = 0; r <= r_max; ++r) {
    places->resize(start);
    indexes_[0]->Lookup(q, r, *flip_masks_[0], places);
    if (places->size() - start >= min_hits) return;
  }
}

long BinaryMap::IndexBytes() const {
  long bytes = 0;
  for (const auto& index : indexes_) bytes += index->MemoryBytes();
  return bytes;
}

void BinaryMap::Write(ModelWriter& w, const std::string& prefix) const {
  w.meta()[prefix] = {{"kind", kind_ == Kind::kLocations ? "locations" : "cells"},
                      {"bits", options_.bits},
                      {"cell_size", options_.cell_size},
                      {"cell_margin", options_.cell_margin},
                      {"table_bytes", options_.table_bytes},
                      {"lsh_tables", options_.lsh_tables},
                      {"places", codes_.size()},
                      {"grid_cols", grid_cols_},
                      {"grid_rows", grid_rows_}};
  w.Put(prefix + ".codes", CodesToMatrix(codes_));
  w.Put(prefix + ".active_mask", CodesToMatrix({active_mask_}));
  Eigen::MatrixXd places(long(codes_.size()), 3);
  for (size_t p = 0; p < codes_.size(); ++p)
    places.row(long(p)) << positions_[p].x(), positions_[p].y(), double(known_[p]);
  w.Put(prefix + ".places", places);
  Eigen::MatrixXd geometry(1, 3);
  geometry << origin_.x(), origin_.y(), id_spacing_;
  w.Put(prefix + ".geometry", geometry);
}

BinaryMap BinaryMap::Read(const ModelReader& r, const std::string& prefix) {
  const auto m = r.Meta<nlohmann::json>(r.meta(), prefix);
  const std::string where = (r.dir() / "model.json").string() + ": field '" + prefix + "'";
  BinaryMap map;
  const auto kind = r.Meta<std::string>(m, "kind");
  if (kind != "locations" && kind != "cells") throw Error(where + ": unknown map kind " + kind);
  map.kind_ = kind == "locations" ? Kind::kLocations : Kind::kCells;
  map.options_.bits = r.Meta<int>(m, "bits");
  map.options_.cell_size = r.Meta<double>(m, "cell_size");
  map.options_.cell_margin = r.Meta<double>(m, "cell_margin");
  map.options_.table_bytes = r.Meta<long>(m, "table_bytes");
  map.options_.lsh_tables = r.Meta<int>(m, "lsh_tables");
  map.options_.Check();
  const auto n = r.Meta<long>(m, "places");
  map.grid_cols_ = r.Meta<long>(m, "grid_cols");
  map.grid_rows_ = r.Meta<long>(m, "grid_rows");
  if (n < 1 || (map.kind_ == Kind::kCells && map.grid_cols_ * map.grid_rows_ != n))
    throw Error(where + ": place count does not match the grid");
  const std::string arrays = (r.dir() / "arrays.bin").string();
  map.codes_ = MatrixToCodes(r.Get(prefix + ".codes", n, 2), arrays);
  const Code mask = MatrixToCodes(r.Get(prefix + ".active_mask", 1, 2), arrays)[0];
  const Eigen::MatrixXd& places = r.Get(prefix + ".places", n, 3);
  map.positions_.resize(size_t(n));
  map.known_.resize(size_t(n));
  for (long p = 0; p < n; ++p) {
    map.positions_[size_t(p)] = places.row(p).head<2>().transpose();
    map.known_[size_t(p)] = places(p, 2) != 0;
    if ((map.codes_[size_t(p)] & ~LowMask(map.options_.bits)) != 0)
      throw Error(arrays + ": " + prefix + ": code " + std::to_string(p) + " has bits above K");
  }
  const Eigen::MatrixXd& g = r.Get(prefix + ".geometry", 1, 3);
  map.origin_ = Eigen::Vector2d(g(0, 0), g(0, 1));
  map.id_spacing_ = g(0, 2);
  map.SetActiveMask(mask);
  return map;
}

}  // namespace slowmark::binary
