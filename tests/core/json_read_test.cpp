// Exact JSON integers (issue 24 §4): no truncation of 0.5, no wrap of 2^32, no -1 as 2^64 - 1.
#include "core/json_read.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

std::string ErrorOf(const std::function<void()>& f) { return testing::ErrorMessageOf(f); }

nlohmann::json Parse(const std::string& text) { return nlohmann::json::parse(text); }

TEST(JsonInt, RefusesNonIntegersAndOutOfRangeValues) {
  for (const char* bad : {"4294967296", "9223372036854775808", "0.5", "1.0", "1e3", "\"3\"", "true", "null", "-1"}) {
    const nlohmann::json j = Parse(std::string(R"({"id": )") + bad + "}");
    const std::string e = ErrorOf([&] { JsonInt(j, "id", 0, 2147483647, "m.json", 4); });
    EXPECT_NE(e.find("m.json:4: field 'id': must be an integer in 0..2147483647 (got "), std::string::npos)
        << bad << ": " << e;
  }
  EXPECT_EQ(JsonInt(Parse(R"({"id": 2147483647})"), "id", 0, 2147483647, "m.json"), 2147483647);
  EXPECT_EQ(JsonInt(Parse(R"({"id": -5})"), "id", -10, 10, "m.json"), -5);
  EXPECT_NE(ErrorOf([] { JsonInt(Parse("{}"), "id", 0, 1, "m.json"); }).find("m.json: field 'id': missing"),
            std::string::npos);
}

TEST(JsonUintValue, SeedsAreNotWrapped) {
  for (const char* bad : {"-1", "18446744073709551616", "1.5"}) {
    const std::string e = ErrorOf([&] { JsonUintValue(Parse(bad), UINT64_MAX, "model.json", 0, "random_seed"); });
    EXPECT_NE(e.find("model.json: field 'random_seed': must be an integer in 0..18446744073709551615"),
              std::string::npos)
        << bad << ": " << e;
  }
  EXPECT_EQ(JsonUintValue(Parse("18446744073709551615"), UINT64_MAX, "f", 0, "s"), UINT64_MAX);
  EXPECT_EQ(JsonUintValue(nlohmann::json(7), UINT64_MAX, "f", 0, "s"), 7u);  // built in memory from an int
}

TEST(JsonGetExact, IntegralTypesUseTheirWholeRange) {
  EXPECT_EQ(JsonGetExact<int>(Parse("-2147483648"), "f", 0, "x"), -2147483648);
  EXPECT_NE(ErrorOf([] { JsonGetExact<int>(Parse("2147483648"), "f", 0, "x"); }).find("must be an integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { JsonGetExact<std::uint64_t>(Parse("-1"), "f", 0, "seed"); }).find("field 'seed'"),
            std::string::npos);
  EXPECT_EQ(JsonGetExact<std::vector<int>>(Parse("[1, 2]"), "f", 0, "cells"), (std::vector<int>{1, 2}));
  EXPECT_NE(ErrorOf([] { JsonGetExact<std::vector<int>>(Parse("[1, 64.5]"), "f", 0, "cells"); })
                .find("field 'cells[1]'"),
            std::string::npos);
  EXPECT_EQ(JsonGetExact<double>(Parse("3"), "f", 0, "x"), 3.0);  // other types as get<T>()
  EXPECT_THROW(JsonGetExact<std::string>(Parse("3"), "f", 0, "x"), nlohmann::json::exception);
}

}  // namespace
}  // namespace slowmark
