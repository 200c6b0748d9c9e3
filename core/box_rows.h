// Box rows: the columns frame,id,x,y,w,h that lead anchors.csv (id = the anchor), labels.csv
// and detections.csv (id = the landmark) (docs/landmarks.md).
//
// Why here: the anchors and landmarks layers write and read the same six columns with the same
// checks; one reader keeps their error messages and ranges the same.
//
// Contract: frame is an integer >= 0, id an integer in 0..1000000, x,y,w,h numbers within the
// pixel limits of core/limits.h with w, h > 0; boxes are written with 2 decimals. Every error
// names the file, the line and the field (core/csv.h CsvReader::Fail). Rows are in increasing
// (frame, id) order and (frame, id) is unique.
#pragma once

#include <string>
#include <vector>

#include "core/csv.h"
#include "core/geometry.h"

namespace slowmark {

struct BoxRow {
  long frame = 0;
  int id = 0;
  Box box;  // pixels
};

// Checks that the header is columns[0, required) then, optionally and in order, the rest of
// `columns`, and nothing else. Errors name line 1 and the column: "missing column", "unknown
// column" (an optional one misnamed), "extra column" ("unknown or extra column" when no column
// is optional), each with the expected header.
void CheckBoxRowHeader(const CsvReader& csv, const std::vector<std::string>& columns, size_t required);
// Columns 0..5 of `row`.
BoxRow ParseBoxRow(const CsvReader& csv, size_t row);
// Does a come before b in (frame, id) order?
inline bool BoxRowBefore(long frame_a, int id_a, long frame_b, int id_b) {
  return frame_a != frame_b ? frame_a < frame_b : id_a < id_b;
}
// Throws naming `row` unless `previous` comes before `current`: "duplicate <noun> <id> in frame
// <frame>" (field 1) or "rows must be in increasing (frame, <column 1>) order" (field 0).
void CheckBoxRowOrder(const CsvReader& csv, size_t row, const BoxRow& previous, const BoxRow& current,
                      const std::string& noun);
// The six fields of a row: frame, id and the box with 2 decimals.
std::vector<std::string> BoxRowFields(long frame, int id, const Box& box);

}  // namespace slowmark
