// Landmark specs: box arithmetic (also across the seam), landmarks.json round trip and errors.
#include "landmarks/landmark_spec.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class LandmarkSpecTest : public testing::TempDirTest {
 protected:
  std::string ErrorOf(const std::string& text) {
    testing::WriteText(root_ / "l.json", text);
    try {
      ReadLandmarks(root_ / "l.json");
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST(LandmarkBox, SpecFromBoxesRoundTripsAcrossTheSeam) {
  const Box anchor{1430, 100, 20, 30};
  const Box landmark{5, 80, 30, 60};  // right of the anchor, past the seam
  const LandmarkSpec s = SpecFromBoxes(anchor, landmark, 1440);
  EXPECT_NEAR(s.offset_x, (1440 + 20 - 1440) / 20.0, 1e-12);  // centre 20 (=1460) vs anchor centre 1440
  EXPECT_NEAR(s.width, 1.5, 1e-12);
  EXPECT_NEAR(s.height, 2.0, 1e-12);
  const Box back = LandmarkBox(s, anchor, 1440);
  EXPECT_NEAR(back.x, 5, 1e-9);
  EXPECT_NEAR(back.y, 80, 1e-9);
  // The offset scales with the anchor: an anchor twice as large gives a box twice as large.
  const Box big = LandmarkBox(s, {700, 50, 40, 60}, 1440);
  EXPECT_NEAR(big.w, 60, 1e-9);
  EXPECT_NEAR(big.CenterX(), 720 + 40, 1e-9);
}

TEST(BoxInImage, VerticalAlwaysHorizontalOnlyForPinholes) {
  EXPECT_TRUE(BoxInImage({1430, 10, 30, 20}, 1440, 240, true));
  EXPECT_FALSE(BoxInImage({1430, 10, 30, 20}, 1440, 240, false));
  EXPECT_FALSE(BoxInImage({10, -1, 30, 20}, 1440, 240, true));
  EXPECT_FALSE(BoxInImage({10, 230, 30, 20}, 1440, 240, true));
}

TEST_F(LandmarkSpecTest, JsonRoundTrip) {
  LandmarkSpec a;
  a.id = 3;
  a.name = "shed window";
  a.anchor = 0;
  a.offset_x = -1.25;
  a.offset_y = 0.125;
  a.width = 2.5;
  a.height = 1.75;
  a.mode = "auto";
  a.defined = {{"score", 0.5}};
  WriteLandmarks(root_ / "l.json", {a});
  const auto back = ReadLandmarks(root_ / "l.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].id, 3);
  EXPECT_EQ(back[0].name, "shed window");
  EXPECT_EQ(back[0].offset_x, -1.25);
  EXPECT_EQ(back[0].height, 1.75);
  EXPECT_EQ(back[0].mode, "auto");
  EXPECT_EQ(back[0].defined["score"], 0.5);
}

TEST_F(LandmarkSpecTest, ErrorsNameFileLineAndField) {
  const std::string head = "{\"format\": \"slowmark-landmarks\", \"format_version\": 1, \"landmarks\": [\n";
  const std::string ok = "{\"id\": 0, \"anchor\": 0, \"offset\": [1, 0], \"size\": [1, 1]}";
  EXPECT_NE(ErrorOf(head + ok + ",\n{\"id\": 0, \"anchor\": 1, \"offset\": [1, 0], \"size\": [1, 1]}]}")
                .find("l.json:3: field 'landmarks[1].id': duplicate"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "{\"id\": 0,\n \"anchor\": 0, \"offset\": [1, 0],\n \"size\": [1, -1]}]}")
                .find("l.json:4: field 'landmarks[0].size'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "{\"id\": 0, \"anchor\": 0, \"size\": [1, 1]}]}").find("field 'landmarks[0].offset': missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "{\"id\": 0, \"anchor\": 0, \"offset\": [1, 0], \"size\": [1, 1], \"mode\": \"x\"}]}")
                .find("landmarks[0].mode"),
            std::string::npos);
  EXPECT_NE(ErrorOf("{\"format\": \"other\"}").find("field 'format'"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"format\": ").find("l.json:1"), std::string::npos);
}

// Issue 24: the seam wrap took one panorama width per step, so a box at x = 1e308 never
// finished; it is one step now, whatever the distance.
TEST(LandmarkBox, HugeCoordinatesWrapInOneStep) {
  const Box anchor{100, 50, 20, 30};
  const LandmarkSpec s = SpecFromBoxes(anchor, {1e308, 0, 10, 10}, 1440);  // returns (used to loop forever)
  EXPECT_TRUE(std::isfinite(s.offset_x));
  EXPECT_LE(std::abs(s.offset_x * anchor.w), 720 + 1e-6);
  const LandmarkSpec far = SpecFromBoxes(anchor, {-1e300, 0, 10, 10}, 1440);
  EXPECT_LE(std::abs(far.offset_x * anchor.w), 720 + 1e-6);
  // Ordinary cases are unchanged: one width across the seam.
  EXPECT_NEAR(SpecFromBoxes({1430, 100, 20, 30}, {5, 80, 30, 60}, 1440).offset_x, 1.0, 1e-12);
}

// The class fuzzing found in recording.json (tests/fuzz/crashes/): nlohmann throws out_of_range,
// not parse_error, for a number beyond double's range; it escaped the reader.
TEST_F(LandmarkSpecTest, NumberBeyondDoubleRangeIsAnError) {
  const std::string e = ErrorOf("{\"format\": \"slowmark-landmarks\", \"format_version\": 1, \"landmarks\": [\n"
                                "{\"id\": 0, \"anchor\": 0, \"offset\": [1e999, 0], \"size\": [1, 1]}]}");
  EXPECT_NE(e.find("l.json"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed JSON"), std::string::npos) << e;
}

// Found by fuzzing (tests/fuzz/crashes/): value("format", "") threw nlohmann::json::type_error
// for a format that is not a string.
TEST_F(LandmarkSpecTest, FormatThatIsNotAStringIsAnError) {
  EXPECT_NE(ErrorOf("{\"format\": 5, \"format_version\": 1, \"landmarks\": []}").find("l.json"),
            std::string::npos);
}

TEST_F(LandmarkSpecTest, OffsetsAndSizesOutsideTheirRangeAreRefused) {
  const std::string head = R"({"format": "slowmark-landmarks", "format_version": 1, "landmarks": [
  {"id": 0, "anchor": 0,
   "offset": )";
  const std::string e = ErrorOf(head + R"([1e308, 0], "size": [1, 1]}]})");
  EXPECT_NE(e.find("l.json:3: field 'landmarks[0].offset': out of range"), std::string::npos) << e;
  const std::string z = ErrorOf(head + R"([0, 0], "size": [1, 5000]}]})");
  EXPECT_NE(z.find("field 'landmarks[0].size': out of range"), std::string::npos) << z;
  EXPECT_EQ(ErrorOf(head + R"([-999, 999], "size": [1000, 0.001]}]})"), "no error");
}

TEST_F(LandmarkSpecTest, IntegersAreReadExactly) {
  const auto with_id = [&](const std::string& id) {
    return ErrorOf(R"({"format": "slowmark-landmarks", "format_version": 1, "landmarks": [
  {"id": )" + id + R"(, "anchor": 0, "offset": [0, 0], "size": [1, 1]}]})");
  };
  for (const char* bad : {"4294967296", "9223372036854775808", "0.5", "1.0", "\"3\"", "true"}) {
    const std::string e = with_id(bad);
    EXPECT_NE(e.find("l.json:2: field 'landmarks[0].id'"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_NE(with_id("4294967296").find("must be an integer in"), std::string::npos);
  EXPECT_EQ(with_id("2147483647"), "no error");
  const std::string v = ErrorOf(R"({"format": "slowmark-landmarks", "format_version": 4294967297, "landmarks": []})");
  EXPECT_NE(v.find("format_version"), std::string::npos) << v;
}

TEST(LandmarkSpecRange, WritersCheckWhatTheReaderChecks) {
  LandmarkSpec s;
  EXPECT_NO_THROW(CheckSpecRange(s));
  s.offset_x = 1e308;
  EXPECT_THROW(CheckSpecRange(s), UsageError);
  s.offset_x = 0;
  s.width = std::nan("");
  EXPECT_THROW(CheckSpecRange(s), UsageError);
}

}  // namespace
}  // namespace slowmark
