#include "core/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class CsvTest : public testing::TempDirTest {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const auto path = root_ / "t.csv";
    testing::WriteText(path, text);
    return path;
  }
  // Expects an Error containing `text`.
  template <typename F>
  void ExpectError(F f, const std::string& text) {
    try {
      f();
      ADD_FAILURE() << "expected an Error containing " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
};

TEST(SplitCsvLine, QuotesAndEmptyFields) {
  EXPECT_EQ(SplitCsvLine("a,b,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvLine(",,"), (std::vector<std::string>{"", "", ""}));
  EXPECT_EQ(SplitCsvLine("\"x,y\",\"say \"\"hi\"\"\""),
            (std::vector<std::string>{"x,y", "say \"hi\""}));
  EXPECT_EQ(SplitCsvLine(""), (std::vector<std::string>{""}));
}

TEST_F(CsvTest, ReadsRowsWithLineNumbers) {
  const CsvReader csv(Write("\xEF\xBB\xBFname,value\r\na,1\n\nb,2.5\n"));
  EXPECT_EQ(csv.header(), (std::vector<std::string>{"name", "value"}));  // BOM and CR stripped
  ASSERT_EQ(csv.rows(), 2u);
  EXPECT_EQ(csv.line(0), 2);
  EXPECT_EQ(csv.line(1), 4);  // the blank line counts
  EXPECT_EQ(csv.Field(1, 0), "b");
  EXPECT_EQ(csv.Number(1, 1), 2.5);
  EXPECT_EQ(csv.Integer(0, 1), 1);
  EXPECT_EQ(csv.Column("value"), 1);
  EXPECT_EQ(csv.Column("nope"), -1);
}

TEST_F(CsvTest, ErrorsNameFileLineAndField) {
  const CsvReader csv(Write("name,value\na,abc\nb,nan\nc,\nd,1e999\ne,1.5\n"));
  ExpectError([&] { csv.Number(0, 1); }, "t.csv:2: field 'value': not a number ('abc')");
  ExpectError([&] { csv.Number(1, 1); }, "t.csv:3: field 'value': NaN");
  ExpectError([&] { csv.Number(2, 1); }, "t.csv:4: field 'value': empty");
  ExpectError([&] { csv.Number(3, 1); }, "t.csv:5: field 'value': not a finite number");
  ExpectError([&] { csv.Integer(4, 1); }, "t.csv:6: field 'value': not an integer");
  ExpectError([&] { csv.RequireColumn("speed"); }, "t.csv:1: field 'speed': missing column");
  EXPECT_FALSE(csv.OptionalNumber(2, 1).has_value());
  EXPECT_EQ(*csv.OptionalNumber(4, 1), 1.5);
}

// Issue 24 §4: numbers are decimal, quotes are closed, column names are unique.
TEST_F(CsvTest, OnlyDecimalNumbers) {
  const CsvReader csv(Write("v\n0x10\n0x1p3\ninfinity\n-nan\n+1.5e3\n.5\n7.\n1e\n"));
  ExpectError([&] { csv.Number(0, 0); }, "t.csv:2: field 'v': not a decimal number ('0x10'");
  ExpectError([&] { csv.Number(1, 0); }, "t.csv:3: field 'v': not a decimal number");
  ExpectError([&] { csv.Number(2, 0); }, "t.csv:4: field 'v': not a finite number");
  ExpectError([&] { csv.Number(3, 0); }, "t.csv:5: field 'v': NaN");
  EXPECT_EQ(csv.Number(4, 0), 1500);
  EXPECT_EQ(csv.Number(5, 0), 0.5);
  EXPECT_EQ(csv.Number(6, 0), 7);
  ExpectError([&] { csv.Number(7, 0); }, "t.csv:9: field 'v': not a number");
}

TEST_F(CsvTest, NumberWithinItsRange) {
  const CsvReader csv(Write("x\n1e308\n-10000\n"));
  ExpectError([&] { csv.NumberWithin(0, 0, 1e4, "m"); }, "t.csv:2: field 'x': out of range ('1e308'; |x| <= 10000 m");
  EXPECT_EQ(csv.NumberWithin(1, 0, 1e4, "m"), -10000);
  EXPECT_FALSE(CsvReader(Write("x,y\n,1\n")).OptionalNumberWithin(0, 0, 1, "m").has_value());
}

TEST_F(CsvTest, UnterminatedQuoteIsRefused) {
  ExpectError([&] { CsvReader(Write("name,zone\na,\"patio\n")); }, "t.csv:2: field 'zone': unterminated quote");
  ExpectError([&] { CsvReader(Write("name,\"zone\na,b\n")); }, "t.csv:1: field 'zone': unterminated quote");
  EXPECT_EQ(CsvReader(Write("name,zone\na,\"pa,tio\"\n")).Field(0, 1), "pa,tio");
  bool open = false;
  SplitCsvLine("a,\"b", &open);
  EXPECT_TRUE(open);
}

TEST_F(CsvTest, DuplicateColumnNamesAreRefused) {
  ExpectError([&] { CsvReader(Write("a,b,a\n1,2,3\n")); },
              "t.csv:1: field 'a': duplicate column name (columns 1 and 3)");
}

TEST_F(CsvTest, TinyNumbersAreFine) {
  const CsvReader csv(Write("v\n1e-310\n"));
  EXPECT_GT(csv.Number(0, 0), 0);
}

TEST_F(CsvTest, FieldCountErrors) {
  ExpectError([&] { CsvReader(Write("a,b,c\n1,2\n")); }, "t.csv:2: field 'c': missing field");
  ExpectError([&] { CsvReader(Write("a,b\n1,2\n1,2,3\n")); },
              "t.csv:3: field 'column 3': extra field");
  ExpectError([&] { CsvReader(Write("")); }, "t.csv:1: empty file");
  ExpectError([&] { CsvReader(root_ / "missing.csv"); }, "missing.csv");
}

TEST_F(CsvTest, HeaderCheckRunsBeforeRows) {
  bool called = false;
  ExpectError(
      [&] {
        CsvReader(Write("a,b\n1,2,3\n"), [&](const CsvReader& c) {
          called = true;
          c.RequireColumn("z");
        });
      },
      "field 'z': missing column");
  EXPECT_TRUE(called);
}

TEST_F(CsvTest, WriterRoundTrip) {
  CsvWriter w({"k", "v"});
  w.AddRow({"plain", "1"});
  w.AddRow({"with,comma", "say \"x\""});
  w.AddRow({"", ""});
  EXPECT_EQ(w.str(), "k,v\nplain,1\n\"with,comma\",\"say \"\"x\"\"\"\n,\n");
  const CsvReader csv(Write(w.str()));
  ASSERT_EQ(csv.rows(), 3u);
  EXPECT_EQ(csv.Field(1, 0), "with,comma");
  EXPECT_EQ(csv.Field(1, 1), "say \"x\"");
  EXPECT_EQ(csv.Field(2, 1), "");
  EXPECT_THROW(w.AddRow({"too", "many", "fields"}), InternalError);
}

TEST(FormatNumber, ShortestExactText) {
  EXPECT_EQ(FormatNumber(3), "3");
  EXPECT_EQ(FormatNumber(-12), "-12");
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(0.25), "0.25");
  for (double v : {0.1 + 0.2, 1.0 / 3.0, 1e-300, -123456.789e10, 6.02214076e23, 5e-324,
                   std::numeric_limits<double>::max()})
    EXPECT_EQ(std::strtod(FormatNumber(v).c_str(), nullptr), v) << FormatNumber(v);
  EXPECT_EQ(FormatFixed(2.0, 2), "2.00");
  EXPECT_EQ(FormatFixed(-1.005, 1), "-1.0");
}

}  // namespace
}  // namespace slowmark
