#include "core/json_read.h"

#include "core/error.h"

namespace slowmark {
namespace {
[[noreturn]] void Refuse(const nlohmann::json& v, const std::string& range, const std::string& file, long line,
                         const std::string& field) {
  ThrowAt(file, line, field, "must be an integer in " + range + " (got " + v.dump() + ")");
}
}  // namespace

std::int64_t JsonIntValue(const nlohmann::json& v, std::int64_t min, std::int64_t max, const std::string& file,
                          long line, const std::string& field) {
  const std::string range = std::to_string(min) + ".." + std::to_string(max);
  if (v.is_number_unsigned()) {  // 0..2^64-1, stored as uint64
    const std::uint64_t u = v.get<std::uint64_t>();
    if (max < 0 || u > std::uint64_t(max) || std::int64_t(u) < min) Refuse(v, range, file, line, field);
    return std::int64_t(u);
  }
  if (v.is_number_integer()) {  // negative values
    const std::int64_t i = v.get<std::int64_t>();
    if (i < min || i > max) Refuse(v, range, file, line, field);
    return i;
  }
  Refuse(v, range, file, line, field);  // floats (0.5, 1.0, 2^64), strings, booleans, null
}

std::uint64_t JsonUintValue(const nlohmann::json& v, std::uint64_t max, const std::string& file, long line,
                            const std::string& field) {
  const std::string range = "0.." + std::to_string(max);
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u > max) Refuse(v, range, file, line, field);
    return u;
  }
  if (v.is_number_integer()) {  // signed storage (negative, or built in memory from an int)
    const std::int64_t i = v.get<std::int64_t>();
    if (i < 0 || std::uint64_t(i) > max) Refuse(v, range, file, line, field);
    return std::uint64_t(i);
  }
  Refuse(v, range, file, line, field);
}

std::int64_t JsonInt(const nlohmann::json& j, const std::string& key, std::int64_t min, std::int64_t max,
                     const std::string& file, long line, const std::string& field) {
  const std::string name = field.empty() ? key : field;
  if (!j.is_object() || !j.contains(key)) ThrowAt(file, line, name, "missing");
  return JsonIntValue(j.at(key), min, max, file, line, name);
}

}  // namespace slowmark
