#include "core/box_rows.h"

#include "core/error.h"
#include "core/limits.h"

namespace slowmark {

void CheckBoxRowHeader(const CsvReader& csv, const std::vector<std::string>& columns, size_t required) {
  std::string expected;
  for (size_t i = 0; i < columns.size(); ++i)
    expected += (i < required ? (i == 0 ? "" : ",") : "[,") + columns[i] + (i < required ? "" : "]");
  const std::string is = " (the header is " + expected + ")";
  const auto& header = csv.header();
  for (size_t i = 0; i < required; ++i)
    if (i >= header.size() || header[i] != columns[i]) ThrowAt(csv.path(), 1, columns[i], "missing column" + is);
  for (size_t i = required; i < header.size() && i < columns.size(); ++i)
    if (header[i] != columns[i]) ThrowAt(csv.path(), 1, header[i], "unknown column" + is);
  if (header.size() > columns.size())
    ThrowAt(csv.path(), 1, header[columns.size()],
            (required == columns.size() ? "unknown or extra column" : "extra column") + is);
}

BoxRow ParseBoxRow(const CsvReader& csv, size_t row) {
  BoxRow r;
  r.frame = csv.Integer(row, 0);
  if (r.frame < 0) csv.Fail(row, 0, "must be >= 0");
  const long id = csv.Integer(row, 1);
  if (id < 0 || id > 1000000) csv.Fail(row, 1, "must be in 0..1000000");
  r.id = int(id);
  r.box = {csv.NumberWithin(row, 2, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 3, kMaxPixelCoordinate, "px"),
           csv.NumberWithin(row, 4, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 5, kMaxPixelCoordinate, "px")};
  if (r.box.w <= 0) csv.Fail(row, 4, "must be > 0 px");
  if (r.box.h <= 0) csv.Fail(row, 5, "must be > 0 px");
  return r;
}

void CheckBoxRowOrder(const CsvReader& csv, size_t row, const BoxRow& previous, const BoxRow& current,
                      const std::string& noun) {
  if (BoxRowBefore(previous.frame, previous.id, current.frame, current.id)) return;
  const bool duplicate = previous.frame == current.frame && previous.id == current.id;
  csv.Fail(row, duplicate ? 1 : 0,
           duplicate ? "duplicate " + noun + " " + std::to_string(current.id) + " in frame " + std::to_string(current.frame)
                     : "rows must be in increasing (frame, " + csv.header()[1] + ") order");
}

std::vector<std::string> BoxRowFields(long frame, int id, const Box& box) {
  return {std::to_string(frame), std::to_string(id), FormatFixed(box.x, 2),
          FormatFixed(box.y, 2), FormatFixed(box.w, 2), FormatFixed(box.h, 2)};
}

}  // namespace slowmark
