// Where a map holds, and where labels came from (issue 22, "the map covers little of the garden, and nothing says so";
// docs/design.md §5 localize): the share of the lawn within `radius_m` of the positions the mapping
// views came from, the largest areas left out, and a top-down picture of both.
//
// The lawn (core/lawn.h) is rasterized in square cells of `cell_m`; a cell counts when its
// centre is drivable. It is covered when its centre lies within radius_m of a mapping position
// (exact Euclidean distance, not a distance transform). A test frame taken within radius_m of
// the mapping path is one the regressors have seen the like of; elsewhere a landmark's
// regressor answers near the positions it knows (docs/localize.md, "Coverage"). In core
// because `landmarks label` (the area labelled from) and `map` both use it.
// Areas left out: the 8-connected components of drivable, uncovered cells of at least
// min_area_m2, largest first, each with its centroid and a compass name relative to the
// lawn's centre ("north-east").
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/lawn.h"

namespace slowmark {

struct CoverageOptions {
  double radius_m = 0.5;      // m: a position covers the lawn within this distance
  double cell_m = 0.1;        // m: raster cell side
  double min_share = 0.6;     // below this share of the lawn covered, the report warns
  double min_area_m2 = 0.5;   // m^2: smaller areas left out are not listed
  int max_areas = 5;          // areas listed, largest first (max 1000)
  void Check() const;
};

struct UncoveredArea {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // m, world (may lie outside the area: a ring's)
  Eigen::Vector2d inside = Eigen::Vector2d::Zero();    // m, world: the area's cell centre nearest its centroid
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // bounding box, m
  double area_m2 = 0;
  std::string where;  // compass name relative to the lawn's centre, e.g. "north-east", "centre"
};

struct CoverageReport {
  CoverageOptions options;
  std::string lawn_source;
  double lawn_m2 = 0;        // drivable lawn, m^2 (cells)
  double covered_m2 = 0;
  double share = 0;          // covered / lawn, 0..1
  long positions = 0;
  std::vector<UncoveredArea> uncovered;  // largest first, at most options.max_areas
  bool low() const { return share < options.min_share; }
  // Several lines: the share, and when low a warning naming the areas to drive through.
  std::string BriefReport(const std::string& what) const;
  nlohmann::json ToJson() const;
};

// The coverage raster: per cell 0 outside the drivable lawn, 1 drivable and uncovered,
// 2 covered. Rows go north to south (row 0 at max y), columns west to east.
struct CoverageGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world position of the north-west corner, m
  double cell_m = 0.1;
  int rows = 0, cols = 0;
  std::vector<unsigned char> cells;
  Eigen::Vector2d Centre(int row, int col) const {
    return {origin.x() + (col + 0.5) * cell_m, origin.y() - (row + 0.5) * cell_m};
  }
};

CoverageGrid RasterizeCoverage(const Lawn& lawn, const std::vector<Eigen::Vector2d>& positions_in_world,
                               const CoverageOptions& options);
CoverageReport ComputeCoverage(const Lawn& lawn, const std::vector<Eigen::Vector2d>& positions_in_world,
                               const CoverageOptions& options = {});

// A top-down PNG: the lawn's covered cells green, uncovered orange, obstacles grey, the
// positions as a dark path, the listed areas numbered. Written atomically.
void WriteCoveragePng(const std::filesystem::path& file, const Lawn& lawn,
                      const std::vector<Eigen::Vector2d>& positions_in_world, const CoverageReport& report,
                      const std::string& title);

}  // namespace slowmark
