// CSV reading and writing with precise error locations.
//
// The formats of slowmark (frames.csv, truth.csv, anchors.csv, labels.csv, estimates.csv, ...)
// are plain comma-separated files with one header row. No quoting is needed by any of them;
// fields containing a comma or a quote are quoted on write and unquoted on read (RFC 4180).
// Every parse error names the file, the 1-based line and the column's name.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace slowmark {

class CsvReader {
 public:
  // Reads the whole file. Throws Error when it is missing, unreadable or has no header, when
  // two header columns have the same name, or when a line ends inside a quoted field.
  // Blank lines and a UTF-8 byte-order mark are skipped. A row whose field count differs
  // from the header's throws, naming the first missing column
  // ("<file>:<line>: field 'yaw': missing field: expected 6 fields (as the header), got 5")
  // or the first extra one ("... field 'column 7': extra field beyond the header: ...").
  explicit CsvReader(const std::filesystem::path& file);
  // As above, but calls check_header(*this) once the header is read (with an empty header
  // when the file has none), before any row is split: header errors win over row errors.
  CsvReader(const std::filesystem::path& file,
            const std::function<void(const CsvReader&)>& check_header);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  size_t rows() const { return rows_.size(); }
  long line(size_t row) const { return lines_[row]; }  // 1-based line in the file

  int Column(const std::string& name) const;             // -1 when absent
  size_t RequireColumn(const std::string& name) const;   // throws "<file>:1: field 'name': missing column"

  const std::string& Field(size_t row, size_t col) const { return rows_[row][col]; }
  // Finite decimal number; throws "<file>:<line>: field '<name>': not a number ('abc')",
  // "... NaN is not allowed", "... not a finite number ('inf')" or, for hexadecimal such as
  // 0x10, "... not a decimal number". Callers check the field's documented range.
  double Number(size_t row, size_t col) const;
  // Empty field -> nullopt; otherwise as Number().
  std::optional<double> OptionalNumber(size_t row, size_t col) const;
  long Integer(size_t row, size_t col) const;  // decimal integer, else throws
  // Number() within the field's documented range |value| <= max_abs; else throws
  // "<file>:<line>: field '<name>': out of range ('1e308'; |<name>| <= 10000 <unit>)".
  double NumberWithin(size_t row, size_t col, double max_abs, const std::string& unit) const;
  std::optional<double> OptionalNumberWithin(size_t row, size_t col, double max_abs, const std::string& unit) const;

  [[noreturn]] void Fail(size_t row, size_t col, const std::string& message) const;

 private:
  [[noreturn]] void FailFieldCount(long line, size_t got) const;

  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<long> lines_;
};

// Splits one CSV line (no trailing newline) into fields, honouring double quotes. With
// unterminated_quote, sets it to whether the line ends inside a quoted field (CsvReader refuses
// such a line: fields hold no line breaks).
std::vector<std::string> SplitCsvLine(const std::string& line);
std::vector<std::string> SplitCsvLine(const std::string& line, bool* unterminated_quote);

// Builds CSV text: a header, then rows. Fields are quoted when needed.
class CsvWriter {
 public:
  explicit CsvWriter(const std::vector<std::string>& header);
  void AddRow(const std::vector<std::string>& fields);  // must match the header's size
  const std::string& str() const { return text_; }

 private:
  size_t columns_;
  std::string text_;
};

// Shortest text that reads back as the same double ("%.17g" trimmed); integers as integers.
std::string FormatNumber(double value);
// Fixed decimals, for human-facing files (e.g. boxes in pixels with 2 decimals).
std::string FormatFixed(double value, int decimals);

}  // namespace slowmark
