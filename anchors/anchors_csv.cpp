#include "anchors/anchors_csv.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"

namespace slowmark {
namespace {
const std::vector<std::string> kAnchorColumns = {"frame", "id", "x", "y", "w", "h", "source", "score", "corners"};
constexpr size_t kRequiredColumns = 8;  // corners is optional
constexpr const char* kHeaderText = "frame,id,x,y,w,h,source,score[,corners]";

void CheckAnchorHeader(const CsvReader& csv) {
  const auto& header = csv.header();
  for (size_t i = 0; i < kRequiredColumns; ++i)
    if (i >= header.size() || header[i] != kAnchorColumns[i])
      ThrowAt(csv.path(), 1, kAnchorColumns[i], std::string("missing column (the header is ") + kHeaderText + ")");
  if (header.size() > kRequiredColumns && header[kRequiredColumns] != kAnchorColumns[kRequiredColumns])
    ThrowAt(csv.path(), 1, header[kRequiredColumns], std::string("unknown column (the header is ") + kHeaderText + ")");
  if (header.size() > kAnchorColumns.size())
    ThrowAt(csv.path(), 1, header[kAnchorColumns.size()], std::string("extra column (the header is ") + kHeaderText + ")");
}

std::optional<std::array<Eigen::Vector2d, 4>> ParseCorners(const CsvReader& csv, size_t row) {
  if (csv.header().size() <= kRequiredColumns || csv.Field(row, kRequiredColumns).empty()) return std::nullopt;
  std::istringstream in(csv.Field(row, kRequiredColumns));
  std::array<double, 8> v;
  for (double& x : v)
    if (!(in >> x) || !std::isfinite(x)) csv.Fail(row, kRequiredColumns, "must be 8 numbers \"x0 y0 ... x3 y3\" or empty");
  std::string rest;
  if (in >> rest) csv.Fail(row, kRequiredColumns, "must be 8 numbers \"x0 y0 ... x3 y3\" or empty");
  return std::array<Eigen::Vector2d, 4>{{{v[0], v[1]}, {v[2], v[3]}, {v[4], v[5]}, {v[6], v[7]}}};
}

std::string FormatCorners(const std::optional<std::array<Eigen::Vector2d, 4>>& corners) {
  if (!corners) return "";
  std::string s;
  for (const Eigen::Vector2d& c : *corners)
    s += (s.empty() ? "" : " ") + FormatFixed(c.x(), 2) + " " + FormatFixed(c.y(), 2);
  return s;
}

AnchorRow ParseAnchorRow(const CsvReader& csv, size_t row) {
  AnchorRow a;
  a.frame = csv.Integer(row, 0);
  if (a.frame < 0) csv.Fail(row, 0, "must be >= 0");
  const long id = csv.Integer(row, 1);
  if (id < 0 || id > 1000000) csv.Fail(row, 1, "must be in 0..1000000");
  a.id = int(id);
  a.box = {csv.NumberWithin(row, 2, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 3, kMaxPixelCoordinate, "px"),
             csv.NumberWithin(row, 4, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 5, kMaxPixelCoordinate, "px")};
  if (a.box.w <= 0) csv.Fail(row, 4, "must be > 0 px");
  if (a.box.h <= 0) csv.Fail(row, 5, "must be > 0 px");
  const std::string& source = csv.Field(row, 6);
  if (source == "detector") {
    a.source = AnchorSource::kDetector;
  } else if (source == "tracker") {
    a.source = AnchorSource::kTracker;
  } else {
    csv.Fail(row, 6, "must be 'detector' or 'tracker' (got '" + source + "')");
  }
  a.score = csv.Number(row, 7);
  a.corners = ParseCorners(csv, row);
  return a;
}

bool Before(const AnchorRow& a, const AnchorRow& b) {
  return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
}
}  // namespace

std::string ToString(AnchorSource source) {
  switch (source) {
    case AnchorSource::kDetector: return "detector";
    case AnchorSource::kTracker: return "tracker";
    case AnchorSource::kOdometry: return "odometry";
  }
  return "?";
}

std::string AnchorsCsv(std::vector<AnchorRow> rows) {
  std::stable_sort(rows.begin(), rows.end(), Before);
  CsvWriter csv(kAnchorColumns);
  for (const AnchorRow& r : rows)
    csv.AddRow({std::to_string(r.frame), std::to_string(r.id), FormatFixed(r.box.x, 2),
                FormatFixed(r.box.y, 2), FormatFixed(r.box.w, 2), FormatFixed(r.box.h, 2),
                ToString(r.source), FormatFixed(r.score, 3), FormatCorners(r.corners)});
  return csv.str();
}

void WriteAnchors(const std::filesystem::path& file, const std::vector<AnchorRow>& rows) {
  WriteFileAtomic(file, AnchorsCsv(rows));
}

std::vector<AnchorRow> ReadAnchors(const std::filesystem::path& file) {
  const CsvReader csv(file, CheckAnchorHeader);
  std::vector<AnchorRow> rows;
  rows.reserve(csv.rows());
  for (size_t row = 0; row < csv.rows(); ++row) {
    rows.push_back(ParseAnchorRow(csv, row));
    if (row > 0 && !Before(rows[row - 1], rows[row])) {
      const AnchorRow& p = rows[row - 1];
      const bool duplicate = p.frame == rows[row].frame && p.id == rows[row].id;
      csv.Fail(row, duplicate ? 1 : 0,
               duplicate ? "duplicate anchor " + std::to_string(p.id) + " in frame " + std::to_string(p.frame)
                         : "rows must be in increasing (frame, id) order");
    }
  }
  return rows;
}

}  // namespace slowmark
