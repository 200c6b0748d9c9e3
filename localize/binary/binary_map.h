// Binary maps (ICRA 2010 §II, eqs. (2)–(4)): K maps B^1..B^K, map i holding bit c^i of every
// place's landmark code. Places are either
//   - location IDs (1D, as in the paper): one place per frame of the mapping run, in driving
//     order, each with the frame's truth position; or
//   - 2D position cells: a square grid over the mapping run's truth positions; a cell's bit i
//     is the majority of bit i over the mapping frames inside it (cells without any frame are
//     "unknown").
// The K maps are stored interleaved (place p's K bits in one 64-bit word), K bits per place.
//
// Likelihood, eq. (4): P(c^i | x) = l_o · c_L^(1/K') if c^i equals map i's bit at x, else l_o,
// for each of the K' active bits (bit removal, §IV-D/E, deactivates maps). The product over
// the active bits is l_o^K' · c_L^(m/K') with m matching bits; the filter uses the
// unnormalized c_L^(m/K') (LikelihoodTable). Unknown cells count as m = 0.
//
// Retrieval (§II-B, for sensor resetting): the places whose code is within a Hamming ball of
// the query on the active bits, through a CodeIndex over the active bits (semantic hashing), or
// with exact-key lookups in L tables of K bits each (LSH, §IV-F; `lsh_tables` > 0).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "localize/binary/code_index.h"

namespace slowmark::binary {

struct BinaryMapOptions {
  int bits = 32;                 // K, code length of the encoder
  double cell_size = 0.5;        // m, side of a 2D cell
  double cell_margin = 1.0;      // m, grid extent beyond the mapped positions
  long table_bytes = 1L << 20;   // S of the retrieval hash table, bytes
  int lsh_tables = 0;            // > 0: codes are LSH keys of bits / lsh_tables bits each
  void Check() const;
};

// Gathers the bits of `code` selected by `mask` into the low bits (software PEXT).
Code CompressBits(Code code, Code mask);

// Unnormalized eq. (4) likelihood c_L^(m / active_bits) for m = 0..active_bits.
std::vector<double> LikelihoodTable(double c_l, int active_bits);

class BinaryMap {
 public:
  enum class Kind { kLocations, kCells };

  // One place per code, in order; positions in metres (world frame).
  static BinaryMap FromLocations(const std::vector<Code>& codes,
                                 const std::vector<Eigen::Vector2d>& positions,
                                 const BinaryMapOptions& options);
  static BinaryMap FromCells(const std::vector<Code>& codes,
                             const std::vector<Eigen::Vector2d>& positions,
                             const BinaryMapOptions& options);

  Kind kind() const { return kind_; }
  const BinaryMapOptions& options() const { return options_; }
  int bits() const { return options_.bits; }
  size_t places() const { return codes_.size(); }
  Code code(size_t place) const { return codes_[place]; }
  bool known(size_t place) const { return known_[place] != 0; }
  const Eigen::Vector2d& position(size_t place) const { return positions_[place]; }
  const std::vector<Code>& codes() const { return codes_; }
  const std::vector<size_t>& known_places() const { return known_list_; }

  // Location IDs: mean distance between consecutive IDs of the mapping run, m.
  double id_spacing() const { return id_spacing_; }
  // Cells: the cell holding (x, y), or -1 outside the grid.
  long CellAt(double x, double y) const {
    const double cx = (x - origin_.x()) / options_.cell_size, cy = (y - origin_.y()) / options_.cell_size;
    if (cx < 0 || cy < 0 || cx >= grid_cols_ || cy >= grid_rows_) return -1;
    return long(cy) * grid_cols_ + long(cx);
  }
  Eigen::Vector2d origin() const { return origin_; }
  long grid_cols() const { return grid_cols_; }
  long grid_rows() const { return grid_rows_; }

  // Bit removal: the maps still in use (bits set in `mask`, within K; at least one).
  Code active_mask() const { return active_mask_; }
  int active_bits() const { return __builtin_popcountll(active_mask_); }
  void SetActiveMask(Code mask);

  // Retrieval: appends places whose code is within Hamming distance r of `query` on the
  // active bits, for r = 0, 1, … max_radius until at least `min_hits` were found (LSH: exact
  // key matches in any table). Unknown cells are never returned.
  void Retrieve(Code query, int max_radius, size_t min_hits, std::vector<int>* places) const;

  // Memory of the codes: active bits per place (the paper's cost per landmark), bytes in total.
  double BytesPerPlace() const { return active_bits() / 8.0; }
  long CodeBytes() const { return long((active_bits() * places() + 7) / 8); }
  long IndexBytes() const;

  void Write(ModelWriter& writer, const std::string& prefix) const;
  static BinaryMap Read(const ModelReader& reader, const std::string& prefix);

 private:
  void BuildIndex();

  Kind kind_ = Kind::kLocations;
  BinaryMapOptions options_;
  std::vector<Code> codes_;
  std::vector<uint8_t> known_;
  std::vector<size_t> known_list_;
  std::vector<Eigen::Vector2d> positions_;
  double id_spacing_ = 0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  long grid_cols_ = 0, grid_rows_ = 0;
  Code active_mask_ = 0;
  // Retrieval: one index per table (semantic hashing: one over the active bits).
  std::vector<Code> table_masks_;
  std::vector<std::shared_ptr<const CodeIndex>> indexes_;
  std::vector<std::shared_ptr<const FlipMaskTable>> flip_masks_;
};

}  // namespace slowmark::binary
