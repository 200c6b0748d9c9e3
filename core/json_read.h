// Exact integer reads from JSON (issue 24 §4: "JSON integers are range-checked, never
// truncated").
//
// Why: nlohmann's get<int>() turns 0.5 into 0 and 2^32 into 0, and get<std::uint64_t>() turns
// -1 into 2^64 - 1 (and 2^64, stored as a float, too). Every reader of slowmark's JSON files
// (landmarks.json, model.json, recording.json, views.json) reads integers through these
// helpers instead: the value must be a JSON integer (not 0.5, 1.0, 1e3, "3" or true) inside the
// field's documented range, else Error names the file, the line (0 = unknown, omitted) and the
// field, as ThrowAt does ("landmarks.json:7: field 'landmarks[0].id': must be an integer in
// 0..2147483647 (got 4294967296)").
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace slowmark {

// The value of v, a JSON integer in [min, max].
std::int64_t JsonIntValue(const nlohmann::json& v, std::int64_t min, std::int64_t max, const std::string& file,
                          long line, const std::string& field);
// The value of v, a non-negative JSON integer <= max (seeds: -1 and 2^64 are refused).
std::uint64_t JsonUintValue(const nlohmann::json& v, std::uint64_t max, const std::string& file, long line,
                            const std::string& field);

// Member `key` of the object j, a JSON integer in [min, max]; Error "missing" when absent.
// `field` names it in errors (default: key).
std::int64_t JsonInt(const nlohmann::json& j, const std::string& key, std::int64_t min, std::int64_t max,
                     const std::string& file, long line = 0, const std::string& field = "");

// get<T>() with exact integers, for the readers' generic field getters: an integral T (not
// bool) is read by JsonIntValue / JsonUintValue over T's whole range, a std::vector of integral
// T element by element; any other T is v.get<T>() (which throws nlohmann::json::exception on a
// wrong type, as before).
template <typename T>
T JsonGetExact(const nlohmann::json& v, const std::string& file, long line, const std::string& field);

namespace internal {
template <typename T>
struct IsIntegerVector : std::false_type {};
template <typename T>
struct IsIntegerVector<std::vector<T>>
    : std::integral_constant<bool, std::is_integral_v<T> && !std::is_same_v<T, bool>> {};

template <typename T>
T JsonInteger(const nlohmann::json& v, const std::string& file, long line, const std::string& field) {
  if constexpr (std::is_unsigned_v<T>) {
    return T(JsonUintValue(v, std::numeric_limits<T>::max(), file, line, field));
  } else {
    return T(JsonIntValue(v, std::numeric_limits<T>::min(), std::numeric_limits<T>::max(), file, line, field));
  }
}
}  // namespace internal

template <typename T>
T JsonGetExact(const nlohmann::json& v, const std::string& file, long line, const std::string& field) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return internal::JsonInteger<T>(v, file, line, field);
  } else if constexpr (internal::IsIntegerVector<T>::value) {
    if (!v.is_array()) return v.get<T>();  // the caller's "wrong type"
    T out;
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(internal::JsonInteger<typename T::value_type>(v[i], file, line,
                                                                  field + "[" + std::to_string(i) + "]"));
    return out;
  } else {
    return v.get<T>();
  }
}

// Member `key` of the object j, read by JsonGetExact (integers exactly); throws Error
// "<where>: field '<key>': missing" or "...: wrong type (<value>)".
template <typename T>
T JsonField(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Error(where + ": field '" + key + "': missing");
  try {
    return JsonGetExact<T>(j.at(key), where, 0, key);
  } catch (const nlohmann::json::exception&) {
    throw Error(where + ": field '" + key + "': wrong type (" + j.at(key).dump() + ")");
  }
}

}  // namespace slowmark
