// Anchor boards hidden in training frames (landmarks/anchor_boards.h): a white board on a
// striped wall must give way to the wall's texture, placed from an anchor row or from a label
// through its spec, across a panorama's seam, without touching the label boxes.
#include "landmarks/anchor_boards.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace slowmark {
namespace {

constexpr int kWidth = 400, kHeight = 160;

// Vertical stripes, 6 px period, values 60-120: a wall of planks (never brighter than 130).
cv::Mat Wall() {
  cv::Mat m(kHeight, kWidth, CV_8UC3);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b::all(uchar(60 + 12 * (x % 6)));
  return m;
}

// A white board around a tag of side `side` centred at (cx, cy), drawn with the default extent.
void DrawBoard(cv::Mat* m, double cx, double cy, double side) {
  const AnchorBoardOptions o;
  for (int shift : {-kWidth, 0, kWidth})
    cv::rectangle(*m, cv::Point(int(cx - o.left * side) + shift + 1, int(cy - o.top * side) + 1),
                  cv::Point(int(cx + o.right * side) + shift - 1, int(cy + o.bottom * side) - 1), cv::Scalar::all(255),
                  cv::FILLED);
}

Recording Panorama(bool wrap = true) {
  Recording r;
  r.info.camera.type = wrap ? CameraModelType::kPanorama : CameraModelType::kPinhole;
  r.info.camera.width = kWidth;
  r.info.camera.height = kHeight;
  for (long f = 10; f < 13; ++f) r.frames.push_back({f, double(f), "", {}, {}, ""});
  return r;
}

LandmarkSpec WindowLeftOfTag() {
  LandmarkSpec s;
  s.id = 4;
  s.anchor = 7;
  s.offset_x = -3;  // three tag sides left of the tag
  s.offset_y = 0;
  s.width = 2;
  s.height = 2;
  return s;
}

int BrightPixels(const cv::Mat& m) {
  cv::Mat grey;
  cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey > 200);
}

TEST(AnchorBoards, AnchorRowBoardGivesWayToTheWall) {
  cv::Mat image = Wall();
  DrawBoard(&image, 200, 70, 20);
  ASSERT_GT(BrightPixels(image), 1000);
  AnchorRow a;
  a.frame = 11;
  a.id = 7;
  a.box = {190, 60, 20, 20};
  const AnchorBoards boards(Panorama(), {}, {WindowLeftOfTag()}, {a}, AnchorBoardOptions());
  ASSERT_EQ(boards.BoardsAt(1).size(), 1u);
  EXPECT_EQ(boards.BoardsAt(1)[0].fill_from, 1);  // the landmark is to the left: fill from the right
  EXPECT_TRUE(boards.BoardsAt(0).empty());
  boards.Hide(1, &image);
  EXPECT_EQ(BrightPixels(image), 0);
  // The board's region is wall again: its mean is the stripes' mean (90).
  EXPECT_NEAR(cv::mean(image(cv::Rect(190, 60, 20, 40)))[0], 90, 12);
}

TEST(AnchorBoards, CornersGiveTheSameBoardInAnyOrder) {
  AnchorRow a;
  a.frame = 10;
  a.id = 7;
  a.box = {190, 60, 20, 20};
  a.corners = std::array<Eigen::Vector2d, 4>{Eigen::Vector2d(210, 80), Eigen::Vector2d(190, 60),
                                             Eigen::Vector2d(190, 80), Eigen::Vector2d(210, 60)};
  const AnchorBoards boards(Panorama(), {}, {}, {a}, AnchorBoardOptions());
  const AnchorBoard& b = boards.BoardsAt(0).at(0);
  const AnchorBoardOptions o;
  EXPECT_NEAR(b.quad[0].x(), 200 - o.left * 20, 1e-9);   // top-left
  EXPECT_NEAR(b.quad[0].y(), 70 - o.top * 20, 1e-9);
  EXPECT_NEAR(b.quad[2].x(), 200 + o.right * 20, 1e-9);  // bottom-right
  EXPECT_NEAR(b.quad[2].y(), 70 + o.bottom * 20, 1e-9);
}

TEST(AnchorBoards, LabelPlacesItsAnchorThroughTheSpec) {
  // The window's box for a 20 px tag at (200, 70): centre 60 px to the left, 40 x 40 px.
  LabelRow l;
  l.frame = 12;
  l.landmark = 4;
  l.box = {120, 50, 40, 40};
  cv::Mat image = Wall();
  DrawBoard(&image, 200, 70, 20);
  cv::rectangle(image, cv::Rect(120, 50, 40, 40), cv::Scalar(0, 0, 255), cv::FILLED);  // the window
  const cv::Mat window_before = image(cv::Rect(120, 50, 40, 40)).clone();
  const AnchorBoards boards(Panorama(), {l}, {WindowLeftOfTag()}, {}, AnchorBoardOptions());
  const AnchorBoard& b = boards.BoardsAt(2).at(0);
  EXPECT_NEAR(0.5 * (b.quad[0].x() + b.quad[1].x()), 200, 1e-9);
  boards.Hide(2, &image);
  EXPECT_EQ(BrightPixels(image), 0);
  EXPECT_EQ(cv::norm(image(cv::Rect(120, 50, 40, 40)), window_before, cv::NORM_INF), 0);  // the label box untouched
}

TEST(AnchorBoards, BoardAcrossThePanoramaSeam) {
  cv::Mat image = Wall();
  DrawBoard(&image, 3, 70, 20);  // both sides of the seam
  ASSERT_GT(BrightPixels(image(cv::Rect(kWidth - 10, 0, 10, kHeight))), 0);
  ASSERT_GT(BrightPixels(image(cv::Rect(0, 0, 10, kHeight))), 0);
  AnchorRow a;
  a.frame = 10;
  a.id = 7;
  a.box = {-7 + kWidth, 60, 20, 20};  // x in [0, width), crossing the seam
  const AnchorBoards boards(Panorama(), {}, {WindowLeftOfTag()}, {a}, AnchorBoardOptions());
  boards.Hide(0, &image);
  EXPECT_EQ(BrightPixels(image), 0);
}

TEST(AnchorBoards, KeptAsRecordedWhenNotHiding) {
  cv::Mat image = Wall();
  DrawBoard(&image, 200, 70, 20);
  const cv::Mat before = image.clone();
  AnchorRow a;
  a.frame = 11;
  a.id = 7;
  a.box = {190, 60, 20, 20};
  AnchorBoardOptions o;
  o.hide = false;
  AnchorBoards(Panorama(), {}, {}, {a}, o).Hide(1, &image);
  EXPECT_EQ(cv::norm(image, before, cv::NORM_INF), 0);
}

TEST(AnchorBoards, OptionsAreChecked) {
  AnchorBoardOptions o;
  o.left = 0.2;  // smaller than the tag itself
  EXPECT_THROW(o.Check(), UsageError);
  o = AnchorBoardOptions();
  o.feather_px = -1;
  EXPECT_THROW(o.Check(), UsageError);
}

}  // namespace
}  // namespace slowmark
