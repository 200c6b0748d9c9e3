// The tag's wall (landmarks/wall_model.h): a square tag and a rectangle beside it on one
// vertical wall, projected into a panorama; the fit from the tag's corners must put the
// rectangle where the projection is, also in close oblique views where box units fail.
#include "landmarks/wall_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "landmarks/landmark_spec.h"

namespace slowmark {
namespace {

// A wall through `tag_centre` (camera frame, metres; y down) running along the horizontal
// `along`; a tag of side `tag` at its centre; points on the wall at (u, v) tag sides.
struct Wall {
  Eigen::Vector3d tag_centre, along;
  double tag = 0.3;
  Eigen::Vector3d At(double u, double v) const { return tag_centre + tag * (u * along + v * Eigen::Vector3d(0, 1, 0)); }
};

const CameraModel kCamera = CameraModel::Panorama(1440, 240, 60 * kPi / 180, 10 * kPi / 180);

Eigen::Vector2d Pixel(const Eigen::Vector3d& p) {
  Eigen::Vector2d px;
  EXPECT_TRUE(kCamera.Project(p, &px));
  return px;
}

std::array<Eigen::Vector2d, 4> TagCorners(const Wall& w) {
  return {Pixel(w.At(-0.5, -0.5)), Pixel(w.At(0.5, -0.5)), Pixel(w.At(0.5, 0.5)), Pixel(w.At(-0.5, 0.5))};
}

// The bounding box of the projected outline of the wall rectangle (centre u, v; size rw, rh),
// densely sampled; x unwrapped around the first point, then wrapped into [0, width).
Box TrueBox(const Wall& w, double u, double v, double rw, double rh) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9, ref = 0;
  for (int i = 0; i <= 400; ++i) {
    const double t = i / 100.0;
    const int edge = std::min(int(t), 3);
    const double f = t - edge;
    const double us[5] = {u - rw / 2, u + rw / 2, u + rw / 2, u - rw / 2, u - rw / 2};
    const double vs[5] = {v - rh / 2, v - rh / 2, v + rh / 2, v + rh / 2, v - rh / 2};
    const Eigen::Vector2d p = Pixel(w.At(us[edge] + f * (us[edge + 1] - us[edge]), vs[edge] + f * (vs[edge + 1] - vs[edge])));
    if (i == 0) ref = p.x();
    const double x = p.x() - 1440 * std::round((p.x() - ref) / 1440);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  }
  Box b{x0, y0, x1 - x0, y1 - y0};
  b.x -= 1440 * std::floor(b.x / 1440);
  return b;
}

Box TagBox(const Wall& w) { return TrueBox(w, 0, 0, 1, 1); }

// Tag 1.2 m ahead and 0.6 m up... seen face on from 3 m, and along the wall from 1.2 m.
Wall FaceOn() { return {{0.4, -0.8, 3.0}, {1, 0, 0}}; }
Wall Oblique() {
  const double a = 65 * kPi / 180;  // the wall turned 65 degrees away from facing the camera
  return {{0.2, -0.6, 1.2}, {std::cos(a), 0, std::sin(a)}};
}

TEST(WallModel, FitRecoversTheWallFromExactCorners) {
  for (const Wall& w : {FaceOn(), Oblique()}) {
    const auto fit = FitWall(kCamera, TagCorners(w));
    ASSERT_TRUE(fit.has_value());
    EXPECT_LT(fit->rms_px, 0.05);
    EXPECT_GT(fit->along.dot(w.along), 0.999);
    EXPECT_NEAR(fit->side, w.tag / w.tag_centre.norm(), 1e-3);
  }
}

TEST(WallModel, RegionBesideAnObliqueTagMatchesTheProjectionWhereBoxUnitsFail) {
  // A gate-like region 3 tag sides left of the tag, 3 x 4 sides large.
  const double u = -3, v = 0.6, rw = 3, rh = 4;
  // Defined face on, where box units and the wall agree.
  const Wall near_face = FaceOn();
  const LandmarkSpec box_spec = SpecFromBoxes(TagBox(near_face), TrueBox(near_face, u, v, rw, rh), 1440);
  const Wall w = Oblique();
  const Box truth = TrueBox(w, u, v, rw, rh);
  const auto fit = FitWall(kCamera, TagCorners(w));
  ASSERT_TRUE(fit.has_value());
  const auto wall_box = WallRegionBox(kCamera, *fit, u, v, rw, rh);
  ASSERT_TRUE(wall_box.has_value());
  EXPECT_GT(IoU(*wall_box, truth, 1440), 0.97);
  EXPECT_LT(IoU(LandmarkBox(box_spec, TagBox(w), 1440), truth, 1440), 0.5);
}

TEST(WallModel, NoisyCornersOfASmallTagStillPlaceTheRegion) {
  Wall far = FaceOn();
  far.tag_centre *= 3;  // 9 m: a tag about 8 px high
  const Box truth = TrueBox(far, -3, 0.6, 3, 4);
  std::array<Eigen::Vector2d, 4> c = TagCorners(far);
  const double jitter[4][2] = {{0.3, -0.3}, {-0.3, 0.2}, {0.25, 0.3}, {-0.2, -0.25}};
  for (int k = 0; k < 4; ++k) c[size_t(k)] += Eigen::Vector2d(jitter[k][0], jitter[k][1]);
  const auto fit = FitWall(kCamera, c);
  ASSERT_TRUE(fit.has_value());
  EXPECT_GT(IoU(*WallRegionBox(kCamera, *fit, -3, 0.6, 3, 4), truth, 1440), 0.8);
}

TEST(WallModel, DrawnBoxRoundTripsAndCrossesTheSeam) {
  // The tag straight behind the camera: its corners straddle the seam.
  Wall behind{{0.1, -0.5, -2.5}, {-1, 0, 0}};
  const std::array<Eigen::Vector2d, 4> c = TagCorners(behind);
  const auto fit = FitWall(kCamera, c);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->rms_px, 0.05);
  const Box drawn = TrueBox(behind, 1.5, 0, 2, 2);
  const auto region = WallRegionOfBox(kCamera, *fit, drawn);
  ASSERT_TRUE(region.has_value());
  EXPECT_NEAR((*region)[0], 1.5, 0.05);
  EXPECT_NEAR((*region)[2], 2.0, 0.1);
  const auto back = WallRegionBox(kCamera, *fit, (*region)[0], (*region)[1], (*region)[2], (*region)[3]);
  ASSERT_TRUE(back.has_value());
  EXPECT_GE(back->x, 0);
  EXPECT_LT(back->x, 1440);
  EXPECT_GT(IoU(*back, drawn, 1440), 0.95);
}

// A region wholly above the camera, close: its box's bottom is at the bottom corners (a
// horizontal edge above the horizon is highest at its middle), not at the bottom edge's
// middle. The region is still recovered, and its projected box is the drawn one.
TEST(WallModel, DrawnBoxAboveTheCameraRoundTrips) {
  const Wall near{{0.3, -0.9, 1.2}, {1, 0, 0}};
  const auto fit = FitWall(kCamera, TagCorners(near));
  ASSERT_TRUE(fit.has_value());
  const Box drawn = TrueBox(near, -2.5, -2.2, 3.5, 2.9);
  const auto region = WallRegionOfBox(kCamera, *fit, drawn);
  ASSERT_TRUE(region.has_value());
  EXPECT_NEAR((*region)[1], -2.2, 0.03);
  EXPECT_NEAR((*region)[3], 2.9, 0.03);
  EXPECT_NEAR((*region)[2], 3.5, 0.03);
  const auto back = WallRegionBox(kCamera, *fit, (*region)[0], (*region)[1], (*region)[2], (*region)[3]);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR(back->y, drawn.y, 0.3);
  EXPECT_NEAR(back->h, drawn.h, 0.3);
  EXPECT_GT(IoU(*back, drawn, 1440), 0.99);
}

TEST(WallModel, DegenerateInputGivesNothing) {
  const std::array<Eigen::Vector2d, 4> same = {Eigen::Vector2d(5, 5), {5, 5}, {5, 5}, {5, 5}};
  EXPECT_FALSE(FitWall(kCamera, same).has_value());
  const auto fit = FitWall(kCamera, TagCorners(FaceOn()));
  ASSERT_TRUE(fit.has_value());
  // A box whose rays run above the wall's horizon never meet it... a box in the sky behind.
  EXPECT_FALSE(WallRegionOfBox(kCamera, *fit, {1100, 0, 20, 10}).has_value());
}

}  // namespace
}  // namespace slowmark
