#include "poses/recording_import.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/recording.h"
#include "core/reproject.h"
#include "core/progress.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::TempDirTest;
using testing::WriteText;

cv::Mat TestImage(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, cv::Scalar::all(seed), cv::Scalar::all(seed + 50));
  return image;
}

class ImportTest : public TempDirTest {
 protected:
  // images/ with `count` PNGs named frame_00.png ... in name order.
  fs::path MakeImages(int count, int width = 64, int height = 48) {
    const fs::path dir = root_ / "photos";
    fs::create_directories(dir);
    for (int i = 0; i < count; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%02d.png", i);
      cv::imwrite((dir / name).string(), TestImage(width, height, i));
    }
    WriteText(dir / "notes.txt", "not an image\n");
    return dir;
  }
  ImportOptions Options(const fs::path& images) {
    ImportOptions o;
    o.images_dir = images;
    o.fps = 10;
    o.camera = "pinhole:50,50,31.5,23.5";
    DefaultProgressOptions().quiet = true;
    return o;
  }
  std::string ImportError(const ImportOptions& o) {
    try {
      ImportRecording(o, root_ / "out");
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(root_ / "out")) << "a failed import left its output";
      return e.what();
    }
    return "";
  }
};

TEST(ImportOptions, DefaultsWithAnInputAndACameraPassCheck) {
  ImportOptions o;
  EXPECT_THROW(o.Check(), UsageError);  // no input
  o.images_dir = "photos";
  o.fps = 5;
  o.camera = "panorama:60";
  EXPECT_NO_THROW(o.Check());
  o.calibration_file = "cal.yml";
  EXPECT_THROW(o.Check(), UsageError);  // both camera sources
  o.calibration_file.clear();
  o.every = 0;
  EXPECT_THROW(o.Check(), UsageError);
  o.every = 1;
  o.fps = 0;
  EXPECT_THROW(o.Check(), UsageError);  // an image folder needs times
}

TEST_F(ImportTest, FolderWithFpsBecomesARecording) {
  const fs::path images = MakeImages(6);
  ImportOptions o = Options(images);
  o.camera_height = 0.45;
  o.camera_pitch = -10 * kPi / 180;
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_EQ(report.frames, 6);
  EXPECT_EQ(report.input_frames, 6);
  EXPECT_EQ(report.time_source, "fps");
  const Recording rec = ReadRecording(root_ / "out");
  ASSERT_EQ(rec.frames.size(), 6u);
  EXPECT_EQ(rec.info.camera.type, CameraModelType::kPinhole);
  EXPECT_EQ(rec.info.camera.width, 64);
  EXPECT_EQ(rec.info.camera.fx, 50);
  EXPECT_EQ(rec.info.camera.cy, 23.5);
  EXPECT_EQ(rec.info.camera_height, 0.45);
  EXPECT_TRUE(rec.info.robot_from_camera.isApprox(ViewRotation(0, o.camera_pitch), 1e-12));
  EXPECT_NEAR(rec.info.frame_rate, 10, 1e-9);
  EXPECT_FALSE(rec.has_odometry);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(rec.frames[i].frame, long(i));
    EXPECT_DOUBLE_EQ(rec.frames[i].t, double(i) / 10);
    EXPECT_EQ(rec.frames[i].image, "images/00000" + std::to_string(i) + ".png");
    EXPECT_FALSE(rec.frames[i].truth);
  }
  // Copied byte for byte.
  EXPECT_EQ(testing::ReadText(rec.ImagePath(3)), testing::ReadText(images / "frame_03.png"));
  std::ostringstream printed;
  report.Print(printed);
  EXPECT_NE(printed.str().find("imported 6 of 6 input frames"), std::string::npos);
}

TEST_F(ImportTest, TimestampsFileWithSelection) {
  const fs::path images = MakeImages(7);
  WriteText(root_ / "times.txt", "# t (s)\n100.0\n100.1\n100.25\n\n100.3\n100.5\n100.55\n100.7\n");
  ImportOptions o = Options(images);
  o.fps = 0;
  o.timestamps_file = root_ / "times.txt";
  o.start = 1;
  o.every = 2;
  o.max_frames = 2;
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_EQ(report.time_source, "timestamps file");
  const Recording rec = ReadRecording(root_ / "out");
  ASSERT_EQ(rec.frames.size(), 2u);
  EXPECT_EQ(rec.frames[0].frame, 1);
  EXPECT_EQ(rec.frames[0].t, 100.1);
  EXPECT_EQ(rec.frames[1].frame, 3);
  EXPECT_EQ(rec.frames[1].t, 100.3);
}

TEST_F(ImportTest, TimestampsFromACsvColumn) {
  const fs::path images = MakeImages(3);
  WriteText(root_ / "odo.csv", "t,x,y,yaw\n0.5,0,0,0\n0.7,1,0,0\n0.9,2,0,0\n");
  ImportOptions o = Options(images);
  o.fps = 0;
  o.timestamps_file = root_ / "odo.csv";
  o.odometry_file = root_ / "odo.csv";
  ImportRecording(o, root_ / "out");
  const Recording rec = ReadRecording(root_ / "out");
  ASSERT_EQ(rec.frames.size(), 3u);
  EXPECT_EQ(rec.frames[2].t, 0.9);
  ASSERT_TRUE(rec.frames[2].odom);
  EXPECT_EQ(rec.frames[2].odom->x, 2);
}

TEST_F(ImportTest, OdometryShorterThanTheFramesLeavesEmptyPosesAndOneWarning) {
  const fs::path images = MakeImages(8);  // t = 0 .. 0.7
  WriteText(root_ / "odo.csv", "t,x,y,yaw,extra\n0.15,1,2,0.1,a\n0.35,1.2,2,0.1,b\n0.45,1.4,2.1,0.3,c\n");
  ImportOptions o = Options(images);
  o.odometry_file = root_ / "odo.csv";
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_EQ(report.odometry_frames, 3);  // t = 0.2, 0.3, 0.4 within [0.15, 0.45]
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("5 of 8 frames lie outside the odometry time span"),
            std::string::npos)
      << report.warnings[0];
  const Recording rec = ReadRecording(root_ / "out");
  EXPECT_TRUE(rec.has_odometry);
  EXPECT_FALSE(rec.frames[0].odom);
  EXPECT_FALSE(rec.frames[1].odom);
  ASSERT_TRUE(rec.frames[2].odom);
  EXPECT_FALSE(rec.frames[5].odom);
  EXPECT_FALSE(rec.frames[7].odom);
}

TEST_F(ImportTest, TruthFromTumCameraPoses) {
  const fs::path images = MakeImages(3);
  // Camera poses of a forward-looking camera, robot at (t, 0) heading +x, camera 0.3 m up.
  WriteText(root_ / "truth.tum",
            "# t x y z qx qy qz qw\n"
            "0 0 0 0.3 -0.5 0.5 -0.5 0.5\n"
            "0.2 0.2 0 0.3 -0.5 0.5 -0.5 0.5\n");
  ImportOptions o = Options(images);
  o.truth_file = root_ / "truth.tum";
  o.truth_frame = TrajectoryFrame::kCamera;
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_EQ(report.truth_frames, 3);
  EXPECT_TRUE(report.warnings.empty());
  const Recording rec = ReadRecording(root_ / "out");
  ASSERT_TRUE(rec.frames[1].truth);
  EXPECT_NEAR(rec.frames[1].truth->x, 0.1, 1e-12);
  EXPECT_NEAR(rec.frames[1].truth->yaw, 0.0, 1e-12);
}

TEST_F(ImportTest, LinkModeHardLinks) {
  const fs::path images = MakeImages(3);
  ImportOptions o = Options(images);
  o.link = true;
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_TRUE(report.linked);
  const Recording rec = ReadRecording(root_ / "out");
  struct stat a {}, b {};
  ASSERT_EQ(stat(rec.ImagePath(1).c_str(), &a), 0);
  ASSERT_EQ(stat((images / "frame_01.png").c_str(), &b), 0);
  EXPECT_EQ(a.st_ino, b.st_ino);
  EXPECT_EQ(a.st_dev, b.st_dev);
}

TEST_F(ImportTest, MixedSizesNameTheFile) {
  const fs::path images = MakeImages(4);
  cv::imwrite((images / "frame_02.png").string(), TestImage(60, 48, 0));
  const std::string error = ImportError(Options(images));
  EXPECT_NE(error.find("frame_02.png: images of mixed size: this one is 60x48"), std::string::npos)
      << error;
}

TEST_F(ImportTest, UnreadableImageNamesTheFile) {
  const fs::path images = MakeImages(3);
  WriteText(images / "frame_01.png", "garbage");
  const std::string error = ImportError(Options(images));
  EXPECT_NE(error.find("frame_01.png: image unreadable"), std::string::npos) << error;
}

TEST_F(ImportTest, OdometryWithNaNNamesFileLineAndField) {
  const fs::path images = MakeImages(3);
  WriteText(root_ / "odo.csv", "t,x,y,yaw\n0,0,0,0\n0.1,nan,0,0\n");
  ImportOptions o = Options(images);
  o.odometry_file = root_ / "odo.csv";
  const std::string error = ImportError(o);
  EXPECT_NE(error.find("odo.csv:3: field 'x'"), std::string::npos) << error;
}

TEST_F(ImportTest, NonMonotonicTimeNamesFileAndLine) {
  const fs::path images = MakeImages(3);
  WriteText(root_ / "times.txt", "0\n0.2\n0.1\n");
  ImportOptions o = Options(images);
  o.fps = 0;
  o.timestamps_file = root_ / "times.txt";
  std::string error = ImportError(o);
  EXPECT_NE(error.find("times.txt:3: field 't': time not increasing"), std::string::npos) << error;

  WriteText(root_ / "odo.tum", "0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n0.4 0 0 0 0 0 0 1\n");
  o = Options(images);
  o.odometry_file = root_ / "odo.tum";
  error = ImportError(o);
  EXPECT_NE(error.find("odo.tum:3: field 't': time not increasing"), std::string::npos) << error;

  WriteText(root_ / "times.txt", "0\n0.2\n");
  o.timestamps_file = root_ / "times.txt";
  o.odometry_file.clear();
  o.fps = 0;
  error = ImportError(o);
  EXPECT_NE(error.find("2 times for 3 images"), std::string::npos) << error;
}

TEST_F(ImportTest, VideoOpenCvCannotOpenIsOneClearError) {
  WriteText(root_ / "clip.mp4", "not a video at all");
  ImportOptions o;
  o.video_file = root_ / "clip.mp4";
  o.camera = "panorama:60";
  DefaultProgressOptions().quiet = true;
  const std::string error = ImportError(o);
  EXPECT_NE(error.find("clip.mp4: OpenCV cannot open this video"), std::string::npos) << error;
}

TEST_F(ImportTest, VideoFramesWithTheirOwnTimeStamps) {
  const fs::path video = root_ / "clip.avi";
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4.0,
                           cv::Size(64, 48));
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV here cannot write MJPG AVI files";
    for (int i = 0; i < 6; ++i) writer.write(TestImage(64, 48, 20 * i));
  }
  ImportOptions o;
  o.video_file = video;
  o.camera = "fisheye:30,30,31.5,23.5,0.01,0,0,0";
  o.every = 2;
  DefaultProgressOptions().quiet = true;
  const ImportReport report = ImportRecording(o, root_ / "out");
  EXPECT_EQ(report.input_frames, 6);
  EXPECT_EQ(report.time_source, "video time stamps");
  const Recording rec = ReadRecording(root_ / "out");
  ASSERT_EQ(rec.frames.size(), 3u);
  EXPECT_EQ(rec.info.camera.type, CameraModelType::kFisheye);
  EXPECT_EQ(rec.frames[1].frame, 2);
  EXPECT_NEAR(rec.frames[1].t, 0.5, 1e-6);
  EXPECT_NEAR(rec.frames[2].t, 1.0, 1e-6);
  EXPECT_NEAR(rec.info.frame_rate, 2.0, 1e-9);
}

TEST_F(ImportTest, ColmapCamerasTxt) {
  const fs::path file = root_ / "cameras.txt";
  WriteText(file,
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "1 OPENCV 64 48 55 56 32.5 24.5 0.01 -0.002 0.0001 0.0002\n");
  const CameraModel c = ReadCalibrationFile(file, 64, 48);
  EXPECT_EQ(c.type, CameraModelType::kPinhole);
  EXPECT_EQ(c.fx, 55);
  EXPECT_EQ(c.cx, 32.0);  // COLMAP's pixel centres are at +0.5
  EXPECT_EQ(c.cy, 24.0);
  EXPECT_EQ(c.distortion[1], -0.002);
  EXPECT_EQ(c.distortion[4], 0.0);
  EXPECT_THROW(ReadCalibrationFile(file, 65, 48), Error);
  WriteText(file, "1 SIMPLE_PINHOLE 64 48 50 32.5 24.5\n2 PINHOLE 64 48 50 50 32.5 24.5\n");
  EXPECT_THROW(ReadCalibrationFile(file, 64, 48), Error);  // two cameras
  WriteText(file, "1 OPENCV_FISHEYE 64 48 30 30 32.5 24.5 0.1 0 0 0\n");
  EXPECT_EQ(ReadCalibrationFile(file, 64, 48).type, CameraModelType::kFisheye);
}

// Found by fuzzing (tests/fuzz/crashes/import): OpenCV's YAML parser let a std::length_error out
// of FileStorage::open for this text; it escaped ReadCalibrationFile.
TEST_F(ImportTest, MalformedOpenCvCalibrationIsAnError) {
  const std::string text(
      "%YAML:1.0\n---\nimage_width\x00\x00\x01$0\nimage_height: 480\nfisheXe_model:"
      " 1\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   : 1"
      "\n   cols: 4\n   dt: d\n   data: [ 0.01, 0.001, 0.! 0. ]\n",
      188);
  WriteText(root_ / "bad.yaml", text);
  try {
    ReadCalibrationFile(root_ / "bad.yaml", 640, 480);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
  // A top level that is not a map: cv::FileStorage::operator[] asserted (found by fuzz_import).
  WriteText(root_ / "list.yaml", "%YAML:1.0\n---\n- 1\n- 2\n");
  EXPECT_THROW(ReadCalibrationFile(root_ / "list.yaml", 640, 480), Error);
  // A stated size beyond int's range: int(4.7e38) was undefined behaviour (fuzz_import, UBSan).
  WriteText(root_ / "wide.yaml", "%YAML:1.0\n---\nimage_width: 4.7e38\n");
  try {
    ReadCalibrationFile(root_ / "wide.yaml", 640, 480);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'image_width'"), std::string::npos) << e.what();
  }
  // A matrix stating 2^31 columns: OpenCV allocated them (17 GB) before reading (fuzz_import).
  WriteText(root_ / "huge.yaml", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 1\n   cols: 2147483647\n"
                                 "   dt: d\n   data: [ 1. ]\n");
  try {
    ReadCalibrationFile(root_ / "huge.yaml", 640, 480);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'camera_matrix'"), std::string::npos) << e.what();
  }
}

TEST_F(ImportTest, OpenCvCalibrationFile) {
  const fs::path file = root_ / "camera.yml";
  {
    cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
    fs << "image_width" << 64 << "image_height" << 48;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 55, 0, 32, 0, 56, 24, 0, 0, 1);
    fs << "distortion_coefficients" << cv::Mat(cv::Mat::zeros(5, 1, CV_64F));
  }
  const CameraModel c = ReadCalibrationFile(file, 64, 48);
  EXPECT_EQ(c.type, CameraModelType::kPinhole);
  EXPECT_EQ(c.fx, 55);
  EXPECT_EQ(c.fy, 56);
  EXPECT_EQ(c.cx, 32);
  try {
    ReadCalibrationFile(file, 128, 48);
    ADD_FAILURE() << "a size mismatch must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'image_width'"), std::string::npos) << e.what();
  }
  const fs::path fisheye = root_ / "fisheye.yml";
  {
    cv::FileStorage fs(fisheye.string(), cv::FileStorage::WRITE);
    fs << "fisheye_model" << 1;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 30, 0, 32, 0, 30, 24, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(4, 1) << 0.1, 0.01, 0.001, 0);
  }
  const CameraModel f = ReadCalibrationFile(fisheye, 64, 48);
  EXPECT_EQ(f.type, CameraModelType::kFisheye);
  EXPECT_EQ(f.k[2], 0.001);
  // Through the import itself.
  const fs::path images = MakeImages(2);
  ImportOptions o = Options(images);
  o.camera.clear();
  o.calibration_file = file;
  ImportRecording(o, root_ / "out");
  EXPECT_EQ(ReadRecording(root_ / "out").info.camera.fy, 56);
}

TEST_F(ImportTest, RefusesAnExistingOutputUnlessOverwrite) {
  const fs::path images = MakeImages(2);
  ImportRecording(Options(images), root_ / "out");
  EXPECT_THROW(ImportRecording(Options(images), root_ / "out"), Error);
  ImportOptions o = Options(images);
  o.overwrite = true;
  o.fps = 20;
  ImportRecording(o, root_ / "out");
  EXPECT_EQ(ReadRecording(root_ / "out").frames[1].t, 0.05);
}

}  // namespace
}  // namespace slowmark
