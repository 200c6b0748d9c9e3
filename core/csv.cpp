#include "core/csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/error.h"

namespace slowmark {

std::vector<std::string> SplitCsvLine(const std::string& line) { return SplitCsvLine(line, nullptr); }

std::vector<std::string> SplitCsvLine(const std::string& line, bool* unterminated_quote) {
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  fields.push_back(cur);
  if (unterminated_quote) *unterminated_quote = quoted;
  return fields;
}

namespace {
const std::string kUtf8Bom = "\xEF\xBB\xBF";

// Whether s (after leading blanks) is a decimal number: [+-] digits [. digits] [e [+-] digits],
// with at least one digit before the exponent. Hexadecimal (0x10), inf and nan spellings are not.
bool IsDecimal(const std::string& s) {
  size_t i = s.find_first_not_of(" \t");
  if (i == std::string::npos) return false;
  auto digits = [&](size_t& k) {
    const size_t start = k;
    while (k < s.size() && s[k] >= '0' && s[k] <= '9') ++k;
    return k - start;
  };
  if (s[i] == '+' || s[i] == '-') ++i;
  size_t mantissa = digits(i);
  if (i < s.size() && s[i] == '.') {
    ++i;
    mantissa += digits(i);
  }
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits(i) == 0) return false;
  }
  return i == s.size();
}
}  // namespace

void CsvReader::FailFieldCount(long line, size_t got) const {
  const std::string counts = "expected " + std::to_string(header_.size()) +
                             " fields (as the header), got " + std::to_string(got);
  if (got < header_.size()) ThrowAt(path_, line, header_[got], "missing field: " + counts);
  ThrowAt(path_, line, "column " + std::to_string(header_.size() + 1),
          "extra field beyond the header: " + counts);
}

CsvReader::CsvReader(const std::filesystem::path& file) : CsvReader(file, nullptr) {}

CsvReader::CsvReader(const std::filesystem::path& file,
                     const std::function<void(const CsvReader&)>& check_header)
    : path_(file.string()) {
  const std::string text = ReadFile(file);
  std::istringstream in(text);
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    bool unterminated = false;
    std::vector<std::string> fields = SplitCsvLine(line, &unterminated);
    if (header_.empty()) {
      if (number == 1 && fields[0].rfind(kUtf8Bom, 0) == 0) fields[0].erase(0, kUtf8Bom.size());
      if (unterminated)
        ThrowAt(path_, number, fields.back(), "unterminated quote in the header (a quoted field must end with \")");
      header_ = std::move(fields);
      std::unordered_map<std::string, size_t> seen;
      for (size_t i = 0; i < header_.size(); ++i) {
        const auto [at, added] = seen.emplace(header_[i], i);
        if (!added)
          ThrowAt(path_, number, header_[i],
                  "duplicate column name (columns " + std::to_string(at->second + 1) + " and " +
                      std::to_string(i + 1) + "): column names must be unique");
      }
      if (check_header) check_header(*this);
      continue;
    }
    if (unterminated)  // before the field count: the open quote swallowed the commas after it
      ThrowAt(path_, number, header_[std::min(fields.size(), header_.size()) - 1],
              "unterminated quote (a quoted field must end with \"; fields hold no line breaks)");
    if (fields.size() != header_.size()) FailFieldCount(number, fields.size());
    rows_.push_back(std::move(fields));
    lines_.push_back(number);
  }
  if (header_.empty()) {
    if (check_header) check_header(*this);
    ThrowAt(path_, 1, "", "empty file: no header row");
  }
}

int CsvReader::Column(const std::string& name) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return int(i);
  return -1;
}

size_t CsvReader::RequireColumn(const std::string& name) const {
  const int c = Column(name);
  if (c < 0) ThrowAt(path_, 1, name, "missing column");
  return size_t(c);
}

void CsvReader::Fail(size_t row, size_t col, const std::string& message) const {
  ThrowAt(path_, lines_[row], col < header_.size() ? header_[col] : "", message);
}

double CsvReader::Number(size_t row, size_t col) const {
  const std::string& s = rows_[row][col];
  if (s.empty()) Fail(row, col, "empty, expected a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') Fail(row, col, "not a number ('" + s + "')");
  if (std::isnan(v)) Fail(row, col, "NaN is not allowed");
  // ERANGE also flags underflow (denormals, 1e-400 -> 0), which is a fine number.
  if (!std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1))
    Fail(row, col, "not a finite number ('" + s + "')");
  if (!IsDecimal(s))  // strtod also reads hexadecimal (0x10, 0x1p3)
    Fail(row, col, "not a decimal number ('" + s + "'; numbers are written in decimal, e.g. 16 or 1.5e-3)");
  return v;
}

std::optional<double> CsvReader::OptionalNumber(size_t row, size_t col) const {
  if (rows_[row][col].empty()) return std::nullopt;
  return Number(row, col);
}

double CsvReader::NumberWithin(size_t row, size_t col, double max_abs, const std::string& unit) const {
  const double v = Number(row, col);
  if (std::abs(v) > max_abs)
    Fail(row, col, "out of range ('" + rows_[row][col] + "'; |" + header_[col] + "| <= " + FormatNumber(max_abs) +
                       (unit.empty() ? "" : " " + unit) + ", see docs/formats.md)");
  return v;
}

std::optional<double> CsvReader::OptionalNumberWithin(size_t row, size_t col, double max_abs,
                                                      const std::string& unit) const {
  if (rows_[row][col].empty()) return std::nullopt;
  return NumberWithin(row, col, max_abs, unit);
}

long CsvReader::Integer(size_t row, size_t col) const {
  const std::string& s = rows_[row][col];
  if (s.empty()) Fail(row, col, "empty, expected an integer");
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE)
    Fail(row, col, "not an integer ('" + s + "')");
  return v;
}

namespace {
std::string Quote(const std::string& field) {
  if (field.find_first_of(",\"\r\n") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void AppendRow(std::string* text, const std::vector<std::string>& fields) {
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) *text += ',';
    *text += Quote(fields[i]);
  }
  *text += '\n';
}
}  // namespace

CsvWriter::CsvWriter(const std::vector<std::string>& header) : columns_(header.size()) {
  AppendRow(&text_, header);
}

void CsvWriter::AddRow(const std::vector<std::string>& fields) {
  SLOWMARK_CHECK(fields.size() == columns_) << "row has " << fields.size() << " fields, header "
                                            << columns_;
  AppendRow(&text_, fields);
}

std::string FormatNumber(double value) {
  if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.0f", value);
    return buf;
  }
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

std::string FormatFixed(double value, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

}  // namespace slowmark
