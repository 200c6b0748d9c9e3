// AprilTagDetector on synthetic images: tags rendered (area-sampled) at known sub-pixel
// positions, so the corner convention (core/camera.h: pixel centres at integers) is checked
// against the truth at every upsampling and decimation; same-id tags stacked in a column are
// all kept on a pinhole image; the panorama seam merge still drops the copy of a tag.
#include "anchors/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace slowmark {
namespace {

// A tag36h11 tag placed by a similarity: tag-image point c (the 10 x 10 cell image of
// apriltag_to_image, cell (0,0) covering [0,1)^2) goes to image point origin + cell * R(angle) c,
// in slowmark's convention.
struct TagPlacement {
  int id = 0;
  Eigen::Vector2d origin{0, 0};
  double cell = 8;      // px per cell
  double angle = 0.0;   // rad
  Eigen::Vector2d ToImage(const Eigen::Vector2d& c) const {
    return origin + cell * (Eigen::Rotation2Dd(angle) * c);
  }
  Eigen::Vector2d ToTag(const Eigen::Vector2d& p) const {
    return Eigen::Rotation2Dd(-angle) * ((p - origin) / cell);
  }
};

class TagRenderer {
 public:
  TagRenderer() : family_(tag36h11_create()) {}
  ~TagRenderer() { tag36h11_destroy(family_); }

  // The outer corners of the black border (what libapriltag reports), in image px.
  std::vector<Eigen::Vector2d> Corners(const TagPlacement& t) const {
    const double a = (family_->total_width - family_->width_at_border) / 2.0;
    const double b = a + family_->width_at_border;
    return {t.ToImage({a, a}), t.ToImage({b, a}), t.ToImage({b, b}), t.ToImage({a, b})};
  }

  // Draws the tag into `image` (8-bit grey, background already set): each pixel is the mean
  // of n x n samples over its area [u - 0.5, u + 0.5) x [v - 0.5, v + 0.5).
  void Draw(const TagPlacement& t, cv::Mat& image, int n = 16) const {
    image_u8_t* tag = apriltag_to_image(family_, t.id);
    const int w = family_->total_width;
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, w),
                                     Eigen::Vector2d(0, w)}) {
      const Eigen::Vector2d p = t.ToImage(c);
      x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
    }
    for (int v = std::max(0, int(std::floor(y0)) - 1); v <= std::min(image.rows - 1, int(std::ceil(y1)) + 1); ++v) {
      for (int u = std::max(0, int(std::floor(x0)) - 1); u <= std::min(image.cols - 1, int(std::ceil(x1)) + 1); ++u) {
        double sum = 0;
        int inside = 0;
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) {
            const Eigen::Vector2d c = t.ToTag({u - 0.5 + (j + 0.5) / n, v - 0.5 + (i + 0.5) / n});
            const int cx = int(std::floor(c.x())), cy = int(std::floor(c.y()));
            if (cx < 0 || cy < 0 || cx >= w || cy >= w) continue;
            ++inside;
            sum += tag->buf[cy * tag->stride + cx] ? kWhite : kBlack;
          }
        }
        if (inside == 0) continue;
        const double background = image.at<uint8_t>(v, u);
        image.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>((sum + (n * n - inside) * background) / (n * n));
      }
    }
    image_u8_destroy(tag);
  }

  static constexpr double kBlack = 30, kWhite = 220;

 private:
  apriltag_family_t* family_;
};

cv::Mat Background(int width, int height) { return cv::Mat(height, width, CV_8UC1, cv::Scalar(130)); }

// A camera's blur (Gaussian, sigma 0.8 px): symmetric, so it moves no edge. libapriltag's edge
// refinement needs it: on 1-px-sharp rendered edges its corners scatter by up to 0.2 px.
void Lens(cv::Mat& image) { cv::GaussianBlur(image, image, cv::Size(0, 0), 0.8); }

Eigen::Vector2d Centre(const std::vector<Eigen::Vector2d>& c) { return 0.25 * (c[0] + c[1] + c[2] + c[3]); }


// Largest distance from an expected corner to the nearest detected corner (any order).
double MaxCornerError(const AnchorDetection& d, const std::vector<Eigen::Vector2d>& truth) {
  double worst = 0;
  for (const Eigen::Vector2d& t : truth) {
    double best = 1e9;
    for (const Eigen::Vector2d& c : d.corners) best = std::min(best, (c - t).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

AprilTagOptions Options(int upsample, double decimation) {
  AprilTagOptions o;
  o.upsample = upsample;
  o.decimation = decimation;
  o.min_decision_margin = 0;
  return o;
}

TEST(AprilTagOptions, CheckNamesTheBadField) {
  EXPECT_NO_THROW(AprilTagOptions().Check());
  AprilTagOptions o;
  o.max_hamming = 3;
  EXPECT_THROW(o.Check(), UsageError);
  o.max_hamming = -1;
  EXPECT_THROW(o.Check(), UsageError);
  o.max_hamming = 2;
  o.refine_edges = false;
  EXPECT_NO_THROW(o.Check());
}

// The half-pixel convention: a tag at a known sub-pixel position comes back within 0.1 px in
// slowmark's convention (libapriltag's own has pixel (0,0) covering [0,1)^2: the corners were
// +0.5 px in x and y at upsample 1, +0.25 px at upsample 2 when taken as centres at integers).
// The tags are turned: on an edge aligned with the pixel grid libapriltag's refine_edges
// (gradients sampled at whole pixels, every sample at the same sub-pixel phase) is off by up
// to 0.24 px measured here, whatever the convention, so an axis-aligned tag tests
// libapriltag's precision rather than the conversion.
TEST(AprilTagDetector, CornersAreInSlowmarksPixelConvention) {
  const TagRenderer renderer;
  struct Case {
    int upsample;
    double decimation;
  };
  for (const Case& k : {Case{1, 1.0}, Case{2, 1.0}, Case{1, 2.0}, Case{2, 2.0}, Case{3, 1.0}}) {
    for (const TagPlacement& t : {TagPlacement{3, {80.37, 30.71}, 8.0, 0.43},
                                  TagPlacement{7, {71.81, 35.26}, 7.3, 0.21},
                                  TagPlacement{11, {130.55, 30.14}, 7.6, 0.95},
                                  TagPlacement{19, {60.12, 80.83}, 6.9, -0.27}}) {
      cv::Mat image = Background(240, 180);
      renderer.Draw(t, image);
      Lens(image);
      const AprilTagDetector detector(Options(k.upsample, k.decimation));
      const std::vector<AnchorDetection> found = detector.Detect(image, false);
      ASSERT_EQ(found.size(), 1u) << "upsample " << k.upsample << " decimation " << k.decimation << " id " << t.id;
      EXPECT_EQ(found[0].id, t.id);
      EXPECT_LT(MaxCornerError(found[0], renderer.Corners(t)), 0.1)
          << "upsample " << k.upsample << " decimation " << k.decimation << " id " << t.id;
    }
  }
}

// Without edge refinement the corners are the quad fit's: the tag is found, still in
// slowmark's convention (no half-pixel offset), if less precisely.
TEST(AprilTagDetector, RefineEdgesOffStillFindsTheTag) {
  const TagRenderer renderer;
  const TagPlacement t{5, {60.37, 40.71}, 8.0, 0.13};
  cv::Mat image = Background(200, 140);
  renderer.Draw(t, image);
  Lens(image);
  for (int upsample : {1, 2}) {
    AprilTagOptions o = Options(upsample, 1.0);
    o.refine_edges = false;
    const std::vector<AnchorDetection> found = AprilTagDetector(o).Detect(image, false);
    ASSERT_EQ(found.size(), 1u) << "upsample " << upsample;
    EXPECT_EQ(found[0].id, t.id);
    EXPECT_LT(MaxCornerError(found[0], renderer.Corners(t)), 0.25) << "upsample " << upsample;
  }
}

// Two tags of one id in a column (libapriltag's umich cubes: every tag is id 0) are two tags:
// both kept on a pinhole image, and on a panorama too (the seam merge needs them to coincide
// in y as well as x).
TEST(AprilTagDetector, KeepsSameIdTagsStackedVertically) {
  const TagRenderer renderer;
  const TagPlacement top{0, {85.3, 12.6}, 6.0, 0.12}, bottom{0, {85.3, 102.2}, 6.0, 0.12};
  cv::Mat image = Background(320, 200);
  renderer.Draw(top, image);
  renderer.Draw(bottom, image);
  Lens(image);
  const double gap = Centre(renderer.Corners(bottom)).y() - Centre(renderer.Corners(top)).y();
  ASSERT_NEAR(Centre(renderer.Corners(bottom)).x(), Centre(renderer.Corners(top)).x(), 1e-9);
  for (bool panorama : {false, true}) {
    std::vector<AnchorDetection> found = AprilTagDetector(Options(2, 1.0)).Detect(image, panorama);
    ASSERT_EQ(found.size(), 2u) << "panorama " << panorama << " (gap " << gap << " px)";
    std::sort(found.begin(), found.end(),
              [](const AnchorDetection& a, const AnchorDetection& b) { return a.box.y < b.box.y; });
    EXPECT_EQ(found[0].id, 0);
    EXPECT_EQ(found[1].id, 0);
    EXPECT_LT(MaxCornerError(found[0], renderer.Corners(top)), 0.1) << "panorama " << panorama;
    EXPECT_LT(MaxCornerError(found[1], renderer.Corners(bottom)), 0.1) << "panorama " << panorama;
  }
}

// Same-id tags side by side on a pinhole image are kept too; on a panorama a tag near the
// left edge is seen twice (again in the pad past the seam) and reported once, with x in
// [0, width).
TEST(AprilTagDetector, SeamMergeOnlyOnPanoramas) {
  const TagRenderer renderer;
  // 600 px wide: the pad is 60 px (seam_pad_fraction 0.1); the tag spans x 6.4..52.0.
  const TagPlacement left{4, {12.4, 40.2}, 4.0, 0.15}, right{4, {400.4, 40.2}, 4.0, 0.15};
  cv::Mat image = Background(600, 160);
  renderer.Draw(left, image);
  cv::Mat one = image.clone();
  Lens(one);
  const std::vector<AnchorDetection> pano = AprilTagDetector(Options(2, 1.0)).Detect(one, true);
  ASSERT_EQ(pano.size(), 1u);
  EXPECT_LT(MaxCornerError(pano[0], renderer.Corners(left)), 0.1);
  EXPECT_EQ(AprilTagDetector(Options(2, 1.0)).Detect(one, false).size(), 1u);
  renderer.Draw(right, image);
  Lens(image);
  EXPECT_EQ(AprilTagDetector(Options(2, 1.0)).Detect(image, false).size(), 2u);
  EXPECT_EQ(AprilTagDetector(Options(2, 1.0)).Detect(image, true).size(), 2u);
}

}  // namespace
}  // namespace slowmark
