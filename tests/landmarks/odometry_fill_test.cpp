// Odometry fill on a ray-cast scene: a textured vertical rectangle that the robot drives away
// from; the truth boxes come from the rendered pixels, not from the fill's projection code.
#include "landmarks/odometry_fill.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

struct Scene {
  int frames = 70;
  double yaw_drift = 0;  // rad per frame added to the odometry's heading (not to the truth)
  int drift_from = 12;    // the frame the drift starts at
  // A wheel slip at frame slip_at: the odometry from there on is turned by slip_yaw (rad) about
  // the robot's position at that frame (a rigid error, as a slip leaves).
  int slip_at = -1;
  double slip_yaw = 0;
  std::vector<int> hidden;  // frames where the rectangle is covered (occluded)
  double turn = 0;          // rad per frame the path curves by (TruePose)
};

// The rectangle (a window in a brick wall): x = 6 m, y in [-0.5, 0.5], z in [0.5, 1.3], facing
// -x; the robot drives away from it on a slant, from (4.5, -0.5) by 0.08 m per frame along
// (-0.6, -0.8), camera 0.3 m up.
constexpr double kX = 6, kY0 = -0.5, kY1 = 0.5, kZ0 = 0.5, kZ1 = 1.3;
// With `turn` (rad per frame) the path curves by that much per frame, from the same start.
Pose2 TruePose(int k, double turn = 0) {
  if (turn == 0) return {4.5 - 0.048 * k, -0.5 - 0.064 * k, std::atan2(-0.8, -0.6)};
  Pose2 p{4.5, -0.5, std::atan2(-0.8, -0.6)};
  for (int i = 0; i < k; ++i) p.x += 0.08 * std::cos(p.yaw), p.y += 0.08 * std::sin(p.yaw), p.yaw += turn;
  return p;
}

// Renders frame k; *truth = the bounding box of the rectangle's pixels (nothing when hidden).
cv::Mat Render(const RecordingInfo& info, int k, double turn, bool hidden, std::optional<Box>* truth) {
  const CameraModel& cam = info.camera;
  const Pose2 p = TruePose(k, turn);
  const Eigen::Matrix3d world_from_camera =
      Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * info.robot_from_camera;
  const Eigen::Vector3d c(p.x, p.y, info.camera_height);
  cv::Mat image(cam.height, cam.width, CV_8UC3);
  std::mt19937 rng(unsigned(100 + k));
  std::uniform_int_distribution<int> noise(-6, 6);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray = world_from_camera * cam.Unproject({double(u), double(v)});
      // The background: stripes fixed in the world (by bearing), plus noise.
      const double bearing = std::atan2(ray.y(), ray.x());
      int g = 110 + int(40 * std::sin(bearing * 9)) + noise(rng);
      cv::Vec3b colour(uchar(g), uchar(g + 20), uchar(g - 10));
      const double t = (kX - c.x()) / ray.x();
      if (t > 0) {
        const Eigen::Vector3d hit = c + t * ray;
        // The wall it is in: y in [-2, 2], z in [0, 2], a brick pattern.
        if (std::abs(hit.y()) <= 2 && hit.z() >= 0 && hit.z() <= 2) {
          const int row = int(hit.z() / 0.1), col = int(std::floor(hit.y() / 0.25 + 0.5 * (row % 2)));
          const bool mortar = hit.z() - 0.1 * row < 0.015 || std::abs(hit.y() / 0.25 + 0.5 * (row % 2) - col) < 0.06;
          colour = mortar ? cv::Vec3b(170, 180, 185) : cv::Vec3b(60, uchar(70 + 8 * ((row * 7 + col * 3) % 5)), 150);
        }
        if (hit.y() >= kY0 && hit.y() <= kY1 && hit.z() >= kZ0 && hit.z() <= kZ1) {
          if (!hidden) {
            x0 = std::min(x0, double(u)), x1 = std::max(x1, double(u)), y0 = std::min(y0, double(v)),
            y1 = std::max(y1, double(v));
            // A window: four dark panes in a white frame and cross, on a red wall band.
            const double a = (hit.y() - kY0) / (kY1 - kY0), b = (hit.z() - kZ0) / (kZ1 - kZ0);
            const bool frame = a < 0.08 || a > 0.92 || b < 0.1 || b > 0.9 || std::abs(a - 0.5) < 0.04 ||
                               std::abs(b - 0.5) < 0.05;
            colour = frame ? cv::Vec3b(235, 235, 235) : cv::Vec3b(uchar(70 + 60 * a), 50, uchar(40 + 50 * b));
          } else {
            colour = cv::Vec3b(60, 90, 60);  // a hedge in front of it
          }
        }
      }
      image.at<cv::Vec3b>(v, u) = colour;
    }
  if (!hidden && x1 >= x0) *truth = Box{x0 - 0.5, y0 - 0.5, x1 - x0 + 1, y1 - y0 + 1};
  else *truth = std::nullopt;
  return image;
}

constexpr int kWidth = 720;

class OdometryFillTest : public testing::TempDirTest {
 protected:
  // Writes the recording; truth_ gets the rendered boxes per frame index.
  Recording Make(const Scene& s) {
    RecordingInfo info;
    info.camera = CameraModel::Panorama(kWidth, 120, 1.0471975511965976, 0.1);
    RecordingWriterOptions wo;
    wo.image_extension = ".png";
    RecordingWriter writer(root_ / "rec", info, wo);
    std::vector<FrameRecord> records;
    truth_.clear();
    for (int k = 0; k < s.frames; ++k) {
      const bool hidden = std::find(s.hidden.begin(), s.hidden.end(), k) != s.hidden.end();
      std::optional<Box> truth;
      const cv::Mat image = Render(info, k, s.turn, hidden, &truth);
      truth_.push_back(truth);
      FrameRecord f;
      f.frame = k;
      f.t = 0.2 * k;
      f.image = writer.WriteImage(f.frame, image);
      f.odom = TruePose(k, s.turn);
      f.odom->yaw += s.yaw_drift * std::max(0, k - s.drift_from);
      if (s.slip_at >= 0 && k >= s.slip_at) {
        const Pose2 at = TruePose(s.slip_at, s.turn);
        const double c = std::cos(s.slip_yaw), sn = std::sin(s.slip_yaw), dx = f.odom->x - at.x, dy = f.odom->y - at.y;
        f.odom->x = at.x + c * dx - sn * dy;
        f.odom->y = at.y + sn * dx + c * dy;
        f.odom->yaw += s.slip_yaw;
      }
      records.push_back(f);
    }
    writer.Commit(records, true, false);
    return ReadRecording(root_ / "rec");
  }
  // Labels: the truth of the first n frames.
  std::vector<LabelRow> FirstLabels(int n) const {
    std::vector<LabelRow> out;
    for (int k = 0; k < n; ++k) out.push_back({k, 3, *truth_[size_t(k)], AnchorSource::kDetector});
    return out;
  }
  std::vector<std::optional<Box>> truth_;
};

TEST_F(OdometryFillTest, CarriesLabelsIntoFarViewsDespiteHeadingDrift) {
  Scene s;
  s.yaw_drift = 0.008;  // 0.23 degree per frame from frame 12: 26 px of this panorama after 57 frames
  const Recording rec = Make(s);
  OdometryFillOptions o;
  o.threads = 2;
  DefaultProgressOptions().quiet = true;
  OdometryFillReport report;
  const std::vector<LabelRow> out = FillLabelsByOdometry(rec, FirstLabels(12), o, &report);
  ASSERT_EQ(report.landmarks, std::vector<int>{3});
  EXPECT_EQ(report.clusters_fitted[0], 1);
  int filled = 0, good = 0;
  double smallest = 1e9;
  for (const LabelRow& l : out) {
    if (l.source != AnchorSource::kOdometry) continue;
    ++filled;
    ASSERT_TRUE(truth_[size_t(l.frame)]);
    const double iou = IoU(l.box, *truth_[size_t(l.frame)], kWidth);
    good += iou >= 0.5;
    smallest = std::min(smallest, l.box.h);
    EXPECT_GE(l.box.w, o.min_box_side);
  }
  EXPECT_EQ(filled, long(report.filled[0]));
  EXPECT_GE(filled, 30) << "of " << s.frames - 12;  // 36: the bricks alias at the far sizes (NCC 0.76-0.86)
  EXPECT_GE(good, filled * 95 / 100) << good << " of " << filled;
  EXPECT_LT(smallest, 20);  // far views: the labels were 40-58 px high
  // Odometry alone would have missed the far views: by frame 50 its heading is off by more
  // than half the box's width.
  const double off_px = s.yaw_drift * (50 - 12) * kWidth / (2 * kPi);
  EXPECT_GT(off_px, 0.5 * truth_[50]->w);
}

TEST_F(OdometryFillTest, SplitsALabelledStretchWhereOdometrySlips) {
  Scene s;
  s.frames = 60;
  s.turn = 0.015;  // a curve: the views of each half have parallax enough to fit
  s.slip_at = 18;  // in the middle of the 36 labelled frames
  s.slip_yaw = 0.3;
  const Recording rec = Make(s);
  OdometryFillOptions o;
  DefaultProgressOptions().quiet = true;
  OdometryFillReport report;
  const std::vector<LabelRow> out = FillLabelsByOdometry(rec, FirstLabels(36), o, &report);
  EXPECT_EQ(report.clusters[0], 2);  // one rectangle does not fit all 36 views: split at the slip
  EXPECT_EQ(report.clusters_fitted[0], 2);
  int filled = 0, good = 0;
  for (const LabelRow& l : out) {
    if (l.source != AnchorSource::kOdometry) continue;
    ++filled;
    ASSERT_TRUE(truth_[size_t(l.frame)]);
    good += IoU(l.box, *truth_[size_t(l.frame)], kWidth) >= 0.5;
  }
  // Without the split nothing would be filled (one rectangle misses the 36 labels);
  // the walk from frame 35 gives 4, then the bricks' aliasing at 10-18 px ends it (NCC < 0.75:
  // the far views are the test above's).
  EXPECT_GE(filled, 3) << "of " << s.frames - 36;
  EXPECT_EQ(good, filled);
}

TEST_F(OdometryFillTest, SkipsHiddenFramesAndRejectsBadInput) {
  Scene s;
  s.frames = 40;
  s.hidden = {20, 21, 22};
  const Recording rec = Make(s);
  OdometryFillOptions o;
  DefaultProgressOptions().quiet = true;
  const std::vector<LabelRow> out = FillLabelsByOdometry(rec, FirstLabels(12), o);
  std::set<long> frames;
  for (const LabelRow& l : out) frames.insert(l.frame);
  for (long k : {20, 21, 22}) EXPECT_FALSE(frames.count(k)) << k;  // covered: no label
  EXPECT_TRUE(frames.count(30));                                 // the walk goes on behind the hedge
  // Too few labels for a fit: nothing filled.
  OdometryFillReport report;
  EXPECT_EQ(FillLabelsByOdometry(rec, FirstLabels(2), o, &report).size(), 2u);
  EXPECT_EQ(report.clusters_fitted[0], 0);
  // Errors: a frame the recording lacks; a recording without odometry; bad options.
  std::vector<LabelRow> bad = FirstLabels(6);
  bad.push_back({500, 3, {1, 1, 9, 9}, AnchorSource::kDetector});
  EXPECT_THROW(FillLabelsByOdometry(rec, bad, o), Error);
  testing::SyntheticScene flat;
  flat.frames = 6;
  const Recording no_odometry = testing::MakeSyntheticRecording(root_ / "flat", flat, false);
  EXPECT_THROW(FillLabelsByOdometry(no_odometry, testing::SyntheticLabels(flat), o), Error);
  o.min_ncc = 1.5;
  EXPECT_THROW(FillLabelsByOdometry(rec, FirstLabels(6), o), UsageError);
}

}  // namespace
}  // namespace slowmark
