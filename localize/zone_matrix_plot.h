// `slowmark report --zones-matrix`: the confusion matrix of `slowmark zones eval --matrix`
// (docs/zones.md; ICRA 2007 Table I) drawn as a PNG: one row per true zone, one column per
// predicted zone and a last "no decision" column; each cell shows its count and is shaded by
// its share of the row (the diagonal green, the rest red, no decision grey).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace slowmark {

// Reads the matrix CSV (header truth,<zone>...,no decision; counts >= 0) and draws it. Throws
// Error naming the file, the line and the field on a malformed file.
cv::Mat DrawZoneMatrix(const std::filesystem::path& matrix_csv);

}  // namespace slowmark
