// Synthetic panorama recordings for the landmarks tests: a textured "landmark" target (and an
// "anchor" square next to it) on a cluttered background, moving and changing size.
#pragma once

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "landmarks/define.h"
#include "landmarks/labels.h"
#include "tests/core/test_dir.h"

namespace slowmark::testing {

struct SyntheticScene {
  int width = 480, height = 120, frames = 30;
  double x0 = 100, speed = 9;   // target left edge in frame 0, px per frame
  double min_h = 28, max_h = 40;  // target height range, px
  double aspect = 1.4;            // target width / height (smaller: an oblique view)
  // Centre row = horizon - rise · height (0: centred on the horizon row; >= 0.5: wholly above it,
  // as a window above a low camera).
  double horizon = 50, rise = 0;
};

inline Box TargetBox(const SyntheticScene& s, int k) {
  const double h = s.min_h + (s.max_h - s.min_h) * (0.5 + 0.5 * std::sin(k * 0.4));
  double x = std::fmod(s.x0 + s.speed * k, double(s.width));
  if (x < 0) x += s.width;
  return {x, s.horizon - s.rise * h - 0.5 * h, s.aspect * h, h};
}
// The anchor: a square right of the target, as tall as 0.6 target heights.
inline Box AnchorBox(const SyntheticScene& s, int k) {
  const Box t = TargetBox(s, k);
  double x = std::fmod(t.x + t.w + 0.1 * t.h, double(s.width));
  return {x, t.CenterY() - 0.3 * t.h, 0.6 * t.h, 0.6 * t.h};
}

inline void Paint(cv::Mat& image, const Box& box, const cv::Mat& pattern) {
  for (int y = 0; y < int(box.h); ++y)
    for (int x = 0; x < int(box.w); ++x) {
      const int px = (int(std::lround(box.x)) + x) % image.cols, py = int(std::lround(box.y)) + y;
      if (py < 0 || py >= image.rows) continue;
      image.at<cv::Vec3b>(py, px) = pattern.at<cv::Vec3b>(y * pattern.rows / int(box.h), x * pattern.cols / int(box.w));
    }
}

inline cv::Mat TargetPattern() {
  cv::Mat p(40, 56, CV_8UC3, cv::Scalar(40, 40, 160));
  cv::rectangle(p, cv::Rect(4, 4, 48, 32), cv::Scalar(230, 230, 230), 3);
  cv::line(p, {28, 4}, {28, 36}, cv::Scalar(230, 230, 230), 3);
  cv::circle(p, {15, 20}, 6, cv::Scalar(20, 200, 20), cv::FILLED);
  return p;
}

inline cv::Mat AnchorPattern() {
  cv::Mat p(8, 8, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::RNG rng(3);
  for (int y = 1; y < 7; ++y)
    for (int x = 1; x < 7; ++x) p.at<cv::Vec3b>(y, x) = rng.uniform(0, 2) ? cv::Vec3b(0, 0, 0) : cv::Vec3b(255, 255, 255);
  return p;
}

// Writes the recording (PNG) with or without the anchor; with `truth`, frame k's truth pose is
// (0.05 k, 1, 0) m, which the target's place in the image follows.
inline Recording MakeSyntheticRecording(const std::filesystem::path& dir, const SyntheticScene& s, bool anchor,
                                        unsigned seed = 5, bool truth = false) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(s.width, s.height, 0.5);
  RecordingWriterOptions wo;
  wo.image_extension = ".png";
  RecordingWriter writer(dir, info, wo);
  std::mt19937 rng(seed);
  const cv::Mat target = TargetPattern(), tag = AnchorPattern();
  std::vector<FrameRecord> records;
  for (int k = 0; k < s.frames; ++k) {
    cv::Mat image(s.height, s.width, CV_8UC3, cv::Scalar(90, 130, 100));
    std::uniform_int_distribution<int> ux(0, s.width - 1), uy(0, s.height - 1), us(3, 14), uc(40, 220);
    for (int n = 0; n < 120; ++n)  // clutter
      cv::rectangle(image, cv::Rect(ux(rng), uy(rng), us(rng), us(rng)), cv::Scalar(uc(rng), uc(rng), uc(rng)), cv::FILLED);
    Paint(image, TargetBox(s, k), target);
    if (anchor) Paint(image, AnchorBox(s, k), tag);
    FrameRecord f;
    f.frame = 10 + k;
    f.t = 0.2 * k;
    f.image = writer.WriteImage(f.frame, image);
    if (truth) f.truth = Pose2{0.05 * k, 1.0, 0.0};
    records.push_back(f);
  }
  writer.Commit(records, false, false);
  return ReadRecording(dir);
}

inline std::vector<AnchorRow> SyntheticAnchors(const SyntheticScene& s, int id = 4) {
  std::vector<AnchorRow> rows;
  for (int k = 0; k < s.frames; ++k) rows.push_back({10 + k, id, AnchorBox(s, k), AnchorSource::kDetector, 90});
  return rows;
}

inline std::vector<LabelRow> SyntheticLabels(const SyntheticScene& s, int landmark = 0) {
  std::vector<LabelRow> rows;
  for (int k = 0; k < s.frames; ++k) rows.push_back({10 + k, landmark, TargetBox(s, k), AnchorSource::kDetector});
  return rows;
}

// A test with the synthetic recording (anchor shown) in root_/rec and its anchors.csv rows.
class AnchoredSceneTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    rec_ = MakeSyntheticRecording(root_ / "rec", scene_, true);
    anchors_ = SyntheticAnchors(scene_);
  }
  DefineContext Context(int anchor = 4) { return {&rec_, &anchors_, anchor, -1, ""}; }
  SyntheticScene scene_;
  Recording rec_;
  std::vector<AnchorRow> anchors_;
};

}  // namespace slowmark::testing
