// Landmark specs: box arithmetic (also across the seam), landmarks.json round trip and errors.
#include "landmarks/landmark_spec.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace slowmark
