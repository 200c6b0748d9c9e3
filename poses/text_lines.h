// Small text helpers of the poses layer's file readers (recording import, calibration, pose
// and timestamp files): trimming, lower case, whole-string numbers, the first data line.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace slowmark::text {

std::string Lower(std::string s);
std::string Trim(const std::string& s);  // without leading and trailing blanks (space, tab, CR, LF)
// The whole string (trimmed) as a double; nullopt when it is not one number. Infinite and NaN
// values are returned as parsed: the callers name what they refuse.
std::optional<double> ToNumber(const std::string& text);
// The first line of `file` that is neither blank nor a '#' comment, trimmed; "" when none.
std::string FirstDataLine(const std::filesystem::path& file);

}  // namespace slowmark::text
