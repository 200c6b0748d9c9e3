#include "poses/colmap_model.h"
#include "poses/colmap_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "core/camera.h"
#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::WriteText;

// The tiny model: 3 cameras (SIMPLE_RADIAL, PINHOLE, OPENCV), 4 images (the 4th has no
// keypoints), 6 points whose keypoints are exact projections; binary/ is COLMAP 3.8's
// model_converter output of text/ (see the README beside them).
fs::path TinyDir() { return fs::path(SLOWMARK_SOURCE_DIR) / "tests/poses/data/colmap_tiny"; }

std::string ErrorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no Error thrown)";
}

void ExpectSameModel(const ColmapModel& a, const ColmapModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, camera] : a.cameras) {
    const ColmapCamera& other = b.cameras.at(id);
    EXPECT_EQ(camera.camera_id, other.camera_id);
    EXPECT_EQ(camera.model, other.model);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    EXPECT_EQ(camera.params, other.params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, image] : a.images) {
    const ColmapImage& other = b.images.at(id);
    EXPECT_EQ(image.image_id, other.image_id);
    EXPECT_EQ(image.camera_from_world_rotation.coeffs(), other.camera_from_world_rotation.coeffs())
        << "image " << id;
    EXPECT_EQ(image.camera_from_world_translation, other.camera_from_world_translation);
    EXPECT_EQ(image.camera_id, other.camera_id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.points2d, other.points2d) << "image " << id;
    EXPECT_EQ(image.point3d_ids, other.point3d_ids) << "image " << id;
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (const auto& [id, point] : a.points) {
    const ColmapPoint3D& other = b.points.at(id);
    EXPECT_EQ(point.point3d_id, other.point3d_id);
    EXPECT_EQ(point.xyz, other.xyz);
    EXPECT_EQ(point.rgb, other.rgb);
    EXPECT_EQ(point.error, other.error);
    EXPECT_EQ(point.track, other.track) << "point " << id;
  }
}

// ---------------------------------------------------------------------------------------
// Reading the tiny model.

TEST(ColmapModel, BinaryAndTextFormsGiveTheSameModel) {
  const ColmapModel text = ReadColmapModel(TinyDir() / "text");
  const ColmapModel binary = ReadColmapModel(TinyDir() / "binary");
  ExpectSameModel(text, binary);
}

TEST(ColmapModel, ReadsTheTinyModelsCamerasImagesAndTracks) {
  const ColmapModel m = ReadColmapModel(TinyDir() / "binary");
  ASSERT_EQ(m.cameras.size(), 3u);
  const ColmapCamera& opencv = m.cameras.at(3);
  EXPECT_EQ(opencv.model, "OPENCV");
  EXPECT_EQ(opencv.width, 800);
  EXPECT_EQ(opencv.height, 600);
  EXPECT_EQ(opencv.params, (std::vector<double>{600, 610, 400, 300, -0.1, 0.02, 0.001, -0.0005}));
  EXPECT_EQ(m.cameras.at(1).model, "SIMPLE_RADIAL");

  ASSERT_EQ(m.images.size(), 4u);
  const ColmapImage& a = m.images.at(1);
  EXPECT_EQ(a.name, "a.png");
  EXPECT_EQ(a.camera_id, 1u);
  ASSERT_EQ(a.points2d.size(), 7u);
  EXPECT_EQ(a.points2d[0], Eigen::Vector2d(100.25, 50.75));
  EXPECT_EQ(a.point3d_ids[0], -1);
  EXPECT_EQ(a.point3d_ids[5], 17);
  EXPECT_EQ(m.images.at(2).name, "sub/b.png");
  EXPECT_TRUE(m.images.at(4).points2d.empty());  // the empty POINTS2D line
  EXPECT_TRUE(m.images.at(4).point3d_ids.empty());

  ASSERT_EQ(m.points.size(), 6u);
  const ColmapPoint3D& p = m.points.at(17);
  EXPECT_EQ(p.xyz, Eigen::Vector3d(-0.5, -0.4, 0.9));
  EXPECT_EQ(p.rgb, (std::array<uint8_t, 3>{{10, 20, 30}}));
  EXPECT_EQ(p.error, 0.42000000000000004);
  using Track = std::vector<std::pair<uint32_t, uint32_t>>;
  EXPECT_EQ(p.track, (Track{{1, 5}, {2, 3}, {3, 2}}));
}

TEST(ColmapModel, CamerasTextReadsACalibrationFileAlone) {
  const std::map<uint32_t, ColmapCamera> cameras =
      ReadCamerasText(TinyDir() / "text" / "cameras.txt");
  ASSERT_EQ(cameras.size(), 3u);
  EXPECT_EQ(cameras.at(2).model, "PINHOLE");
  EXPECT_EQ(cameras.at(2).params, (std::vector<double>{510, 505, 319.5, 240.5}));
  EXPECT_NE(ErrorMessage([] { ReadCamerasText("/nonexistent/cameras.txt"); })
                .find("/nonexistent/cameras.txt"),
            std::string::npos);
}

TEST(ColmapModel, CameraModelTableMatchesColmap) {
  const std::vector<std::pair<std::string, int>> expected = {
      {"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},  {"SIMPLE_RADIAL", 4},        {"RADIAL", 5},
      {"OPENCV", 8},         {"OPENCV_FISHEYE", 8}, {"FULL_OPENCV", 12},   {"FOV", 5},
      {"SIMPLE_RADIAL_FISHEYE", 4}, {"RADIAL_FISHEYE", 5}, {"THIN_PRISM_FISHEYE", 12}};
  for (int id = 0; id < static_cast<int>(expected.size()); ++id) {
    const auto by_id = FindColmapCameraModel(id);
    ASSERT_TRUE(by_id) << id;
    EXPECT_EQ(by_id->name, expected[id].first);
    EXPECT_EQ(by_id->num_params, expected[id].second);
    const auto by_name = FindColmapCameraModel(expected[id].first);
    ASSERT_TRUE(by_name);
    EXPECT_EQ(by_name->id, id);
  }
  EXPECT_FALSE(FindColmapCameraModel(11));
  EXPECT_FALSE(FindColmapCameraModel(-1));
  EXPECT_FALSE(FindColmapCameraModel("pinhole"));
}

// ---------------------------------------------------------------------------------------
// Poses and reprojection.

TEST(ColmapModel, CenterInWorldIsMinusRTransposeT) {
  ColmapImage image;
  // 90 degrees about z: R = [0 -1 0; 1 0 0; 0 0 1], so R^T t = (2, -1, 3) for t = (1, 2, 3).
  image.camera_from_world_rotation = Eigen::Quaterniond(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  image.camera_from_world_translation = Eigen::Vector3d(1, 2, 3);
  EXPECT_LT((image.CenterInWorld() - Eigen::Vector3d(-2, 1, -3)).norm(), 1e-15);
  EXPECT_LT(image.PointInCamera(image.CenterInWorld()).norm(), 1e-15);
  Eigen::Matrix3d world_from_camera;
  world_from_camera << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_LT((image.WorldFromCameraRotation() - world_from_camera).norm(), 1e-15);
}

TEST(ColmapModel, TinyModelCentresAreWhereTheImagesWereTaken) {
  // The generator placed the cameras at these centres, looking at (0, 0, 0.3).
  const ColmapModel m = ReadColmapModel(TinyDir() / "text");
  const std::map<uint32_t, Eigen::Vector3d> centres = {
      {1, {4.0, 0.5, 1.5}}, {2, {0.5, 4.2, 1.2}}, {3, {-3.5, -2.5, 2.0}}, {4, {0.0, -4.0, 1.0}}};
  for (const auto& [id, centre] : centres) {
    const ColmapImage& image = m.images.at(id);
    EXPECT_LT((image.CenterInWorld() - centre).norm(), 1e-12) << "image " << id;
    const Eigen::Vector3d axis = image.WorldFromCameraRotation().col(2);  // optical axis
    EXPECT_GT(axis.dot((Eigen::Vector3d(0, 0, 0.3) - centre).normalized()), 1 - 1e-12);
  }
}

TEST(ColmapModel, TinyModelKeypointsReprojectExactly) {
  const ColmapModel m = ReadColmapModel(TinyDir() / "binary");
  for (uint32_t id : {1u, 2u, 3u}) {
    const ColmapReprojectionStats stats = ReprojectionStats(m, id);
    EXPECT_EQ(stats.behind_camera, 0);
    EXPECT_LT(stats.max_error, 1e-9) << "image " << id;
    EXPECT_LT(MeanReprojectionError(m, id), 1e-9);
  }
  EXPECT_EQ(ReprojectionStats(m, 1).observations, 6);  // the unmatched keypoint is left out
  EXPECT_TRUE(std::isnan(MeanReprojectionError(m, 4)));  // no keypoints
  EXPECT_NE(ErrorMessage([&] { MeanReprojectionError(m, 99); }).find("no image 99"),
            std::string::npos);
}

ColmapCamera Camera(const std::string& model, std::vector<double> params) {
  ColmapCamera camera;
  camera.camera_id = 7;
  camera.model = model;
  camera.width = 640;
  camera.height = 480;
  camera.params = std::move(params);
  return camera;
}

std::vector<ColmapCamera> ProjectableCameras() {
  return {Camera("SIMPLE_PINHOLE", {500, 320, 240}),
          Camera("PINHOLE", {500, 520, 321, 239}),
          Camera("SIMPLE_RADIAL", {500, 320, 240, -0.08}),
          Camera("RADIAL", {500, 320, 240, -0.08, 0.01}),
          Camera("OPENCV", {500, 520, 321, 239, -0.08, 0.01, 0.002, -0.001}),
          Camera("OPENCV_FISHEYE", {300, 310, 320, 240, 0.05, -0.01, 0.002, -0.0003}),
          Camera("FULL_OPENCV", {500, 520, 321, 239, -0.08, 0.01, 0.002, -0.001, 0.001, 0.02,
                                 -0.003, 0.0005})};
}

// A model with one image seeing one point, whose keypoint is `offset` from its projection.
ColmapModel OnePointModel(const ColmapCamera& camera, const Eigen::Vector3d& point_in_camera,
                          const Eigen::Vector2d& offset) {
  ColmapModel m;
  m.cameras[camera.camera_id] = camera;
  ColmapImage image;
  image.image_id = 3;
  image.camera_id = camera.camera_id;
  image.name = "frame.png";
  image.camera_from_world_rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 0.5).normalized()));
  image.camera_from_world_translation = Eigen::Vector3d(0.7, -1.2, 2.5);
  Eigen::Vector2d pixel;
  if (!ProjectColmap(camera, point_in_camera, &pixel)) pixel = Eigen::Vector2d(10, 10);
  image.points2d = {pixel + offset};
  image.point3d_ids = {42};
  ColmapPoint3D point;
  point.point3d_id = 42;
  point.xyz = image.WorldFromCameraRotation() *
              (point_in_camera - image.camera_from_world_translation);
  point.track = {{3, 0}};
  m.images[3] = image;
  m.points[42] = point;
  return m;
}

TEST(ColmapModel, PointOnTheKeypointsRayReprojectsToZero) {
  for (const ColmapCamera& camera : ProjectableCameras()) {
    const Eigen::Vector3d on_ray = 3.5 * Eigen::Vector3d(0.25, -0.15, 1.0);
    EXPECT_LT(MeanReprojectionError(OnePointModel(camera, on_ray, {0, 0}), 3), 1e-9)
        << camera.model;
    EXPECT_NEAR(MeanReprojectionError(OnePointModel(camera, on_ray, {3, -4}), 3), 5.0, 1e-9)
        << camera.model;
    const ColmapReprojectionStats behind =
        ReprojectionStats(OnePointModel(camera, -on_ray, {0, 0}), 3);
    EXPECT_EQ(behind.observations, 0);
    EXPECT_EQ(behind.behind_camera, 1);
    EXPECT_TRUE(std::isnan(behind.mean_error));
  }
}

Eigen::Vector2d Project(const ColmapCamera& camera, const Eigen::Vector3d& p) {
  Eigen::Vector2d pixel(-1, -1);
  EXPECT_TRUE(ProjectColmap(camera, p, &pixel)) << camera.model;
  return pixel;
}

TEST(ColmapModel, ProjectionAgreesWithOpenCV) {
  const std::vector<cv::Point3d> points = {{0.3, -0.2, 1.0}, {-0.5, 0.4, 2.0}, {0.05, 0.6, 1.5}};
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  for (const ColmapCamera& camera : ProjectableCameras()) {
    if (camera.model != "OPENCV" && camera.model != "FULL_OPENCV" &&
        camera.model != "OPENCV_FISHEYE")
      continue;
    const std::vector<double>& p = camera.params;
    const cv::Matx33d k(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
    const std::vector<double> dist(p.begin() + 4, p.end());
    std::vector<cv::Point2d> expected;
    if (camera.model == "OPENCV_FISHEYE")
      cv::fisheye::projectPoints(points, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist);
    else
      cv::projectPoints(points, zero, zero, k, dist, expected);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d got = Project(camera, {points[i].x, points[i].y, points[i].z});
      EXPECT_NEAR(got.x(), expected[i].x, 1e-9) << camera.model << " point " << i;
      EXPECT_NEAR(got.y(), expected[i].y, 1e-9) << camera.model << " point " << i;
    }
  }
}

TEST(ColmapModel, RadialModelsAreOpenCVWithTheirTermsOnly) {
  const Eigen::Vector3d p(0.3, -0.25, 1.2);
  EXPECT_LT((Project(Camera("SIMPLE_RADIAL", {500, 320, 240, -0.08}), p) -
             Project(Camera("OPENCV", {500, 500, 320, 240, -0.08, 0, 0, 0}), p)).norm(), 1e-9);
  EXPECT_LT((Project(Camera("RADIAL", {500, 320, 240, -0.08, 0.01}), p) -
             Project(Camera("OPENCV", {500, 500, 320, 240, -0.08, 0.01, 0, 0}), p)).norm(), 1e-9);
  EXPECT_LT((Project(Camera("SIMPLE_PINHOLE", {500, 320, 240}), p) -
             Project(Camera("PINHOLE", {500, 500, 320, 240}), p)).norm(), 1e-12);
}

TEST(ColmapModel, PixelConventionIsHalfAPixelFromSlowmarks) {
  // COLMAP: the optical axis hits (cx, cy); a centred 640x480 camera has cx = 320, the
  // corner between the middle pixels, which slowmark calls 319.5.
  const ColmapCamera colmap = Camera("PINHOLE", {400, 400, 320, 240});
  EXPECT_EQ(Project(colmap, {0, 0, 2}), Eigen::Vector2d(320, 240));
  EXPECT_EQ(SlowmarkPixelFromColmap({0.5, 0.5}), Eigen::Vector2d(0, 0));
  CameraModel slowmark = CameraModel::Pinhole(640, 480, 1.2);
  const ColmapCamera same = Camera("PINHOLE", {slowmark.fx, slowmark.fy, slowmark.cx + 0.5,
                                               slowmark.cy + 0.5});
  const Eigen::Vector3d p(0.4, -0.1, 1.7);
  Eigen::Vector2d expected;
  ASSERT_TRUE(slowmark.Project(p, &expected));
  EXPECT_LT((SlowmarkPixelFromColmap(Project(same, p)) - expected).norm(), 1e-9);
}

TEST(ColmapModel, ProjectRejectsPointsBehindAndUnsupportedModels) {
  Eigen::Vector2d pixel;
  const ColmapCamera pinhole = Camera("PINHOLE", {400, 400, 320, 240});
  EXPECT_FALSE(ProjectColmap(pinhole, {0.1, 0.1, -1}, &pixel));
  EXPECT_FALSE(ProjectColmap(pinhole, {0.1, 0.1, 0}, &pixel));
  EXPECT_FALSE(ColmapCanProject("FOV"));
  EXPECT_TRUE(ColmapCanProject("OPENCV"));
  EXPECT_NE(ErrorMessage([&] { ProjectColmap(Camera("FOV", {1, 1, 1, 1, 0.1}), {0, 0, 1}, &pixel); })
                .find("FOV"),
            std::string::npos);
  EXPECT_NE(ErrorMessage([&] { ProjectColmap(Camera("PINHOLE", {1, 1, 1}), {0, 0, 1}, &pixel); })
                .find("PINHOLE needs 4 parameters, got 3"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------
// Choosing the form; writing.

class ColmapModelFiles : public testing::TempDirTest {};

TEST_F(ColmapModelFiles, ReadModelPrefersBinaryAndFallsBackToText) {
  ColmapModel text = ReadColmapModel(TinyDir() / "text");
  text.cameras.at(1).width = 1234;  // marks the text form
  WriteColmapModelText(text, root_);
  EXPECT_EQ(ReadColmapModel(root_).cameras.at(1).width, 1234);
  for (const char* name : {"cameras.bin", "images.bin"})  // incomplete: still text
    fs::copy_file(TinyDir() / "binary" / name, root_ / name);
  EXPECT_EQ(ReadColmapModel(root_).cameras.at(1).width, 1234);
  fs::copy_file(TinyDir() / "binary" / "points3D.bin", root_ / "points3D.bin");
  EXPECT_EQ(ReadColmapModel(root_).cameras.at(1).width, 640);  // all three .bin: binary
  fs::remove(root_ / "images.txt");
  fs::remove(root_ / "images.bin");
  const std::string message = ErrorMessage([&] { ReadColmapModel(root_); });
  EXPECT_NE(message.find(root_.string() + ": not a COLMAP sparse model"), std::string::npos)
      << message;
}

TEST_F(ColmapModelFiles, TextWriterRoundTripsExactly) {
  const ColmapModel binary = ReadColmapModel(TinyDir() / "binary");
  WriteColmapModelText(binary, root_ / "out");
  ExpectSameModel(ReadColmapModel(root_ / "out"), binary);
  // Unusual values survive too.
  ColmapModel m = binary;
  m.images.at(2).camera_from_world_translation = Eigen::Vector3d(1e-300, -0.0, 1.0 / 3);
  m.points.at(11).xyz = Eigen::Vector3d(123456789.123456789, -1e-17, 2.0 / 7);
  m.points.at(11).error = -1;  // COLMAP's "not computed"
  WriteColmapModelText(m, root_ / "odd");
  ExpectSameModel(ReadColmapModel(root_ / "odd"), m);
}

TEST_F(ColmapModelFiles, ColmapReadsWhatTheWriterWrites) {
  if (std::system("colmap help >/dev/null 2>&1") != 0) GTEST_SKIP() << "colmap not installed";
  const ColmapModel text = ReadColmapModel(TinyDir() / "text");
  WriteColmapModelText(text, root_ / "ours");
  fs::create_directories(root_ / "converted");
  const std::string command = "colmap model_converter --input_path '" + (root_ / "ours").string() +
                              "' --output_path '" + (root_ / "converted").string() +
                              "' --output_type BIN >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  ExpectSameModel(ReadColmapModel(root_ / "converted"), text);
}

TEST_F(ColmapModelFiles, WriterRejectsNamesTheTextFormCannotHold) {
  ColmapModel m = ReadColmapModel(TinyDir() / "text");
  for (const std::string bad : {"", "two\nlines", " padded.png", "trailing.png "}) {
    m.images.at(1).name = bad;
    EXPECT_NE(ErrorMessage([&] { WriteColmapModelText(m, root_); }).find("cannot be written"),
              std::string::npos)
        << bad;
  }
  m = ReadColmapModel(TinyDir() / "text");
  m.cameras.at(2).params.pop_back();
  EXPECT_NE(ErrorMessage([&] { WriteColmapModelText(m, root_); }).find("PINHOLE needs 4"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(root_ / "cameras.txt"));  // nothing written on a failed check
}

// ---------------------------------------------------------------------------------------
// Bad text.

struct TextEdit {
  std::string file;      // cameras.txt, images.txt, points3D.txt
  int line;              // 1-based line to replace
  std::string content;   // its new content; "<delete>" removes it
  std::string expected;  // substring of the error message
};

std::string EditLine(const std::string& text, int line, const std::string& content) {
  std::istringstream in(text);
  std::string out, current;
  for (int n = 1; std::getline(in, current); ++n) {
    if (n == line) {
      if (content == "<delete>") continue;
      current = content;
    }
    out += current + "\n";
  }
  return out;
}

TEST_F(ColmapModelFiles, BadTextLinesFailNamingFileLineAndField) {
  const std::vector<TextEdit> edits = {
      {"cameras.txt", 5, "2 PINHOLE 640 480 510.0 505.0 319.5",
       "cameras.txt:5: field 'params': PINHOLE needs 4 parameters, got 3"},
      {"cameras.txt", 5, "2 PINHOLE 64O 480 510.0 505.0 319.5 240.5",
       "cameras.txt:5: field 'width': '64O' is not an integer"},
      {"cameras.txt", 5, "2 PINHOLE 0 480 510.0 505.0 319.5 240.5",
       "cameras.txt:5: field 'width': '0' out of range"},
      {"cameras.txt", 4, "1 SIMPLE_RADIALX 640 480 500 320 240 -0.05",
       "cameras.txt:4: field 'model': unknown camera model 'SIMPLE_RADIALX'"},
      {"cameras.txt", 6, "3 OPENCV 800 600 600 610 400 300 nan 0.02 0.001 -0.0005",
       "cameras.txt:6: field 'params[4]': 'nan' is not finite"},
      {"cameras.txt", 5, "1 PINHOLE 640 480 510.0 505.0 319.5 240.5",
       "cameras.txt:5: field 'camera_id': duplicate id 1"},
      {"cameras.txt", 5, "2 PINHOLE", "cameras.txt:5: expected at least 4 fields"},
      {"images.txt", 7,
       "2 0.03725727755244637 0.046019106596152846 0.7758505861905628 -0.6281321556847985 0 "
       "0.29343074869221697 4.38678679624642 9 sub/b.png",
       "images.txt:7: field 'camera_id': image 2 names camera 9"},
      {"images.txt", 5, "1 abc 0 0 0 0 0 1 1 a.png", "images.txt:5: field 'qw': 'abc' is not a number"},
      {"images.txt", 5, "1 0 0 0 0 0 0 1 1 a.png", "images.txt:5: field 'qvec': the rotation quaternion is zero"},
      {"images.txt", 5, "1 1 0 0 0", "images.txt:5: expected at least 9 fields"},
      {"images.txt", 5, "1 1 0 0 0 0 0 1 1", "images.txt:5: field 'name': missing"},
      {"images.txt", 5, "2 1 0 0 0 0 0 1 2 again.png", "images.txt:7: field 'image_id': duplicate id 2"},
      {"images.txt", 8, "319.5 274.27928651931813 11 192.28566385320215 270.949785802468",
       "images.txt:8: field 'points2d': expected triples (x, y, point3d_id), got 5 fields"},
      {"images.txt", 6, "100.25 50.75 -2", "images.txt:6: field 'points2d[0].point3d_id': '-2' out of range"},
      {"images.txt", 6, "100.25 inf -1", "images.txt:6: field 'points2d[0].y': 'inf' is not finite"},
      {"images.txt", 12, "<delete>", "images.txt:11: field 'points2d': missing the POINTS2D line"},
      {"images.txt", 12, "1 2 99", "names point 99, which is not in the points3D file"},
      {"points3D.txt", 4, "11 0.0 0.0 0.0 255 0 0 0.36 1 1 2 0 3",
       "points3D.txt:4: field 'track': expected pairs (image_id, point2d_idx), got 5 fields"},
      {"points3D.txt", 5, "12 1.0 0.5 0.2 0 255 0 0.37 1 2 9 1",
       "points3D.txt:5: field 'track': point 12 names image 9, which is not in the images file"},
      {"points3D.txt", 5, "12 1.0 0.5 0.2 0 255 0 0.37 1 50 2 1",
       "points3D.txt:5: field 'track': point 12 names keypoint 50 of image 1, which has 7"},
      {"points3D.txt", 5, "12 1.0 0.5 0.2 0 256 0 0.37 1 2 2 1", "points3D.txt:5: field 'g': '256' out of range"},
      {"points3D.txt", 9, "11 1.2 -0.6 0.6 128 128 128 0.45 1 6 3 3",
       "points3D.txt:9: field 'point3d_id': duplicate id 11"},
  };
  for (const TextEdit& edit : edits) {
    const fs::path dir = root_ / "model";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
      std::string text = ReadText(TinyDir() / "text" / name);
      if (edit.file == name) text = EditLine(text, edit.line, edit.content);
      WriteText(dir / name, text);
    }
    const std::string message = ErrorMessage([&] { ReadColmapModel(dir); });
    EXPECT_NE(message.find((dir / edit.file).string()), std::string::npos) << message;
    EXPECT_NE(message.find(edit.expected), std::string::npos)
        << "expected '" << edit.expected << "' in: " << message;
  }
}

// ---------------------------------------------------------------------------------------
// Bad binary.

void PutU64(std::string* bytes, size_t offset, uint64_t value) {
  for (int i = 0; i < 8; ++i) (*bytes)[offset + i] = static_cast<char>(value >> (8 * i));
}
void PutU32(std::string* bytes, size_t offset, uint32_t value) {
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<char>(value >> (8 * i));
}

using BinaryReader = std::function<void(const fs::path&)>;
const std::vector<std::pair<std::string, BinaryReader>>& BinaryReaders() {
  static const std::vector<std::pair<std::string, BinaryReader>> readers = {
      {"cameras.bin", [](const fs::path& f) { ReadCamerasBinary(f); }},
      {"images.bin", [](const fs::path& f) { ReadImagesBinary(f); }},
      {"points3D.bin", [](const fs::path& f) { ReadPoints3DBinary(f); }}};
  return readers;
}

TEST_F(ColmapModelFiles, TruncatedBinaryFailsAtEveryCutNamingFileAndByte) {
  for (const auto& [name, read] : BinaryReaders()) {
    const std::string bytes = ReadText(TinyDir() / "binary" / name);
    const fs::path file = root_ / name;
    for (size_t cut = 0; cut < bytes.size(); ++cut) {
      WriteText(file, bytes.substr(0, cut));
      const std::string message = ErrorMessage([&] { read(file); });
      EXPECT_EQ(message.rfind(file.string() + ": byte ", 0), 0u) << message;
      EXPECT_NE(message.find("truncated"), std::string::npos) << name << " cut " << cut << ": " << message;
    }
    // One byte short: cameras.bin fails on its last parameter; in the others the count of
    // the last record's keypoints or track already promises more bytes than are left.
    WriteText(file, bytes.substr(0, bytes.size() - 1));
    const std::string short_by_one = ErrorMessage([&] { read(file); });
    if (name == "cameras.bin")
      EXPECT_NE(short_by_one.find(": byte " + std::to_string(bytes.size() - 8) + ": field 'params["),
                std::string::npos) << short_by_one;
    else
      EXPECT_NE(short_by_one.find("records need at least"), std::string::npos) << short_by_one;
    WriteText(file, bytes + "xyz");
    EXPECT_NE(ErrorMessage([&] { read(file); }).find("3 unexpected bytes after the last record"),
              std::string::npos);
  }
}

TEST_F(ColmapModelFiles, HugeBinaryCountsFailCleanly) {
  const fs::path file = root_ / "corrupt.bin";
  const std::string images = ReadText(TinyDir() / "binary" / "images.bin");
  const size_t first_name = 8 + 4 + 7 * 8 + 4;
  const size_t first_count = images.find('\0', first_name) + 1;  // num_points2d of image 1
  const std::string points = ReadText(TinyDir() / "binary" / "points3D.bin");
  const size_t first_track = 8 + 8 + 3 * 8 + 3 + 8;
  struct Case {
    std::string bytes;
    size_t offset;
    BinaryReader read;
    std::string field;
  };
  const std::vector<Case> cases = {
      {ReadText(TinyDir() / "binary" / "cameras.bin"), 0, BinaryReaders()[0].second, "num_cameras"},
      {images, 0, BinaryReaders()[1].second, "num_reg_images"},
      {images, first_count, BinaryReaders()[1].second, "num_points2d"},
      {points, 0, BinaryReaders()[2].second, "num_points3d"},
      {points, first_track, BinaryReaders()[2].second, "track_length"}};
  for (const Case& c : cases)
    for (const uint64_t count : {uint64_t(1) << 60, ~uint64_t(0), uint64_t(1) << 32}) {
      std::string bytes = c.bytes;
      PutU64(&bytes, c.offset, count);
      WriteText(file, bytes);
      const std::string message = ErrorMessage([&] { c.read(file); });  // not bad_alloc
      EXPECT_NE(message.find(": byte " + std::to_string(c.offset) + ": field '" + c.field +
                             "': truncated"),
                std::string::npos)
          << message;
    }
}

TEST_F(ColmapModelFiles, CorruptBinaryFieldsFailNamingByteAndField) {
  const std::string cameras = ReadText(TinyDir() / "binary" / "cameras.bin");
  const fs::path file = root_ / "cameras.bin";
  std::string bytes = cameras;
  PutU32(&bytes, 12, 99);
  WriteText(file, bytes);
  EXPECT_NE(ErrorMessage([&] { ReadCamerasBinary(file); })
                .find("cameras.bin: byte 12: field 'model_id': unknown camera model id 99"),
            std::string::npos);

  bytes = cameras;
  const double nan = std::nan("");
  uint64_t bits;
  std::memcpy(&bits, &nan, 8);
  PutU64(&bytes, 32, bits);
  WriteText(file, bytes);
  EXPECT_NE(ErrorMessage([&] { ReadCamerasBinary(file); })
                .find("cameras.bin: byte 32: field 'params[0]': not finite"),
            std::string::npos);

  bytes = cameras;  // the second camera takes the first one's id
  const int first_params = FindColmapCameraModel(static_cast<int>(bytes[12]))->num_params;
  const size_t second = 8 + 24 + 8 * first_params;
  std::memcpy(&bytes[second], &bytes[8], 4);
  WriteText(file, bytes);
  EXPECT_NE(ErrorMessage([&] { ReadCamerasBinary(file); })
                .find("cameras.bin: byte " + std::to_string(second) + ": field 'camera_id': duplicate id"),
            std::string::npos);

  // An image naming a missing camera, through the whole-model reader.
  fs::create_directories(root_ / "model");
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"})
    fs::copy_file(TinyDir() / "binary" / name, root_ / "model" / name);
  bytes = ReadText(TinyDir() / "binary" / "images.bin");
  PutU32(&bytes, 8 + 4 + 7 * 8, 99);
  WriteText(root_ / "model" / "images.bin", bytes);
  EXPECT_NE(ErrorMessage([&] { ReadColmapModel(root_ / "model"); })
                .find("images.bin: byte 8: field 'camera_id': image"),
            std::string::npos);
}

TEST_F(ColmapModelFiles, UnterminatedImageNameIsTruncated) {
  std::string bytes(8 + 4 + 7 * 8 + 4, '\0');
  PutU64(&bytes, 0, 1);
  const double one = 1.0;  // qw: a valid rotation, so the reader gets to the name
  uint64_t bits;
  std::memcpy(&bits, &one, 8);
  PutU64(&bytes, 12, bits);
  bytes += "a_name_without_its_terminating_nul";
  const fs::path file = root_ / "images.bin";
  WriteText(file, bytes);
  EXPECT_NE(ErrorMessage([&] { ReadImagesBinary(file); })
                .find("images.bin: byte 72: field 'name': truncated (no terminating NUL)"),
            std::string::npos);
}

}  // namespace
}  // namespace slowmark
