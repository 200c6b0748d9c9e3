#include "core/truth.h"

#include <set>
#include <tuple>

#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"

namespace slowmark {
namespace {
const std::vector<std::string> kTruthColumns = {"frame", "kind", "id", "x", "y",
                                                "w", "h", "visible"};

void CheckTruthHeader(const CsvReader& csv) {
  const auto& header = csv.header();
  for (size_t i = 0; i < kTruthColumns.size(); ++i) {
    if (i >= header.size() || header[i] != kTruthColumns[i])
      ThrowAt(csv.path(), 1, kTruthColumns[i],
              "missing column (the header is frame,kind,id,x,y,w,h,visible)");
  }
  if (header.size() > kTruthColumns.size())
    ThrowAt(csv.path(), 1, header[kTruthColumns.size()],
            "unknown or extra column (the header is frame,kind,id,x,y,w,h,visible)");
}

TruthRow ParseTruthRow(const CsvReader& csv, size_t row) {
  TruthRow t;
  t.frame = csv.Integer(row, 0);
  if (t.frame < 0) csv.Fail(row, 0, "must be >= 0");
  t.kind = csv.Field(row, 1);
  if (t.kind != "tag" && t.kind != "landmark")
    csv.Fail(row, 1, "must be 'tag' or 'landmark' (got '" + t.kind + "')");
  const long id = csv.Integer(row, 2);
  if (id < 0 || id > 1000000) csv.Fail(row, 2, "must be in 0..1000000");
  t.id = int(id);
  t.box = {csv.NumberWithin(row, 3, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 4, kMaxPixelCoordinate, "px"),
           csv.NumberWithin(row, 5, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 6, kMaxPixelCoordinate, "px")};
  if (t.box.w < 0) csv.Fail(row, 5, "must be >= 0");
  if (t.box.h < 0) csv.Fail(row, 6, "must be >= 0");
  const long visible = csv.Integer(row, 7);
  if (visible != 0 && visible != 1) csv.Fail(row, 7, "must be 0 or 1");
  t.visible = visible == 1;
  return t;
}
}  // namespace

std::string TruthCsv(const std::vector<TruthRow>& rows) {
  CsvWriter csv(kTruthColumns);
  for (const TruthRow& r : rows)
    csv.AddRow({std::to_string(r.frame), r.kind, std::to_string(r.id), FormatFixed(r.box.x, 2),
                FormatFixed(r.box.y, 2), FormatFixed(r.box.w, 2), FormatFixed(r.box.h, 2),
                r.visible ? "1" : "0"});
  return csv.str();
}

std::vector<TruthRow> ReadTruth(const std::filesystem::path& file) {
  return ReadTruth(file, nullptr);
}

std::vector<TruthRow> ReadTruth(const std::filesystem::path& file, std::vector<long>* lines) {
  const CsvReader csv(file, CheckTruthHeader);
  std::vector<TruthRow> rows;
  rows.reserve(csv.rows());
  std::set<std::tuple<long, std::string, int>> seen;
  for (size_t row = 0; row < csv.rows(); ++row) {
    rows.push_back(ParseTruthRow(csv, row));
    const TruthRow& t = rows.back();
    if (row > 0 && t.frame < rows[row - 1].frame)
      csv.Fail(row, 0, "frames must not decrease (" + std::to_string(t.frame) + " after " +
                           std::to_string(rows[row - 1].frame) + ")");
    if (!seen.insert({t.frame, t.kind, t.id}).second)
      csv.Fail(row, 2, "duplicate " + t.kind + " " + std::to_string(t.id) + " in frame " +
                           std::to_string(t.frame));
    if (lines) lines->push_back(csv.line(row));
  }
  return rows;
}

}  // namespace slowmark
