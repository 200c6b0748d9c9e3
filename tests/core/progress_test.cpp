#include "core/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core/utility.hpp>
#include <algorithm>

#include "core/error.h"
#include <string>

namespace slowmark {
namespace {

// Everything written to a tmpfile.
std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += char(c);
  return text;
}

int Count(const std::string& text, char c) { return int(std::count(text.begin(), text.end(), c)); }

TEST(ProgressOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(ProgressOptions().Check());
  ProgressOptions o;
  o.force_mode = 3;
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.plain_interval_s = -1;
  EXPECT_THROW(o.Check(), UsageError);
}

TEST(Progress, PlainModeWritesLines) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressOptions o;
  o.force_mode = 2;
  o.plain_interval_s = 0;
  o.stream = f;
  {
    Progress p("render", 3, o);
    p.Advance();
    p.Advance();
    p.Advance();
    EXPECT_EQ(p.done(), 3);
  }  // the destructor finishes
  const std::string text = Contents(f);
  std::fclose(f);
  EXPECT_EQ(Count(text, '\r'), 0) << text;
  EXPECT_EQ(Count(text, '\n'), 4) << text;  // three updates and the final line
  EXPECT_NE(text.find("render: 1/3"), std::string::npos) << text;
  EXPECT_NE(text.find("render: 3/3 (100%)"), std::string::npos) << text;
  EXPECT_NE(text.find("took"), std::string::npos) << text;
}

TEST(Progress, PlainModeIsRateLimited) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.force_mode = 2;
  o.plain_interval_s = 3600;
  o.stream = f;
  {
    Progress p("slow", 1000, o);
    for (int i = 0; i < 1000; ++i) p.Advance();
    p.Finish();
    p.Finish();  // idempotent
  }
  const std::string text = Contents(f);
  std::fclose(f);
  EXPECT_EQ(Count(text, '\n'), 1) << text;
  EXPECT_NE(text.find("slow: 1000/1000"), std::string::npos) << text;
}

TEST(Progress, BarModeRedrawsOneLine) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.force_mode = 1;
  o.stream = f;
  {
    Progress p("bar", 10, o);
    p.Advance(10);
  }
  const std::string text = Contents(f);
  std::fclose(f);
  EXPECT_GE(Count(text, '\r'), 1) << text;
  EXPECT_EQ(Count(text, '\n'), 1) << text;
  EXPECT_NE(text.find("[##############################]"), std::string::npos) << text;
}

TEST(Progress, QuietWritesNothing) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.quiet = true;
  o.force_mode = 2;
  o.plain_interval_s = 0;
  o.stream = f;
  {
    Progress p("quiet", 5, o);
    for (int i = 0; i < 5; ++i) p.Advance();
    p.Finish();
    EXPECT_EQ(p.done(), 5);
  }
  EXPECT_EQ(Contents(f), "");
  std::fclose(f);
}

TEST(Progress, ParallelAdvanceCountsEverything) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.force_mode = 2;
  o.plain_interval_s = 0;
  o.stream = f;
  Progress p("parallel", 2000, o);
  cv::parallel_for_(cv::Range(0, 2000), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) p.Advance();
  });
  p.Finish();
  EXPECT_EQ(p.done(), 2000);
  const std::string text = Contents(f);
  std::fclose(f);
  EXPECT_NE(text.find("parallel: 2000/2000"), std::string::npos);
}

}  // namespace
}  // namespace slowmark
