#include "anchors/anchors_csv.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/box_rows.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"

namespace slowmark {
namespace {
const std::vector<std::string> kAnchorColumns = {"frame", "id", "x", "y", "w", "h", "source", "score", "corners"};
constexpr size_t kRequiredColumns = 8;  // corners is optional

void CheckAnchorHeader(const CsvReader& csv) { CheckBoxRowHeader(csv, kAnchorColumns, kRequiredColumns); }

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
  const BoxRow b = ParseBoxRow(csv, row);
  a.frame = b.frame;
  a.id = b.id;
  a.box = b.box;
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

bool Before(const AnchorRow& a, const AnchorRow& b) { return BoxRowBefore(a.frame, a.id, b.frame, b.id); }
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
  for (const AnchorRow& r : rows) {
    std::vector<std::string> fields = BoxRowFields(r.frame, r.id, r.box);
    fields.insert(fields.end(), {ToString(r.source), FormatFixed(r.score, 3), FormatCorners(r.corners)});
    csv.AddRow(fields);
  }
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
    if (row > 0)
      CheckBoxRowOrder(csv, row, {rows[row - 1].frame, rows[row - 1].id, {}}, {rows[row].frame, rows[row].id, {}}, "anchor");
  }
  return rows;
}

}  // namespace slowmark
