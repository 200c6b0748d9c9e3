// COLMAP sparse models (cameras, images, points3D) in COLMAP's text and binary forms
// (docs/design.md §5, poses: ground truth for real recordings).
//
// Why: COLMAP reconstructs the camera poses of a real recording; slowmark reads its model,
// aligns it to odometry (poses/similarity.h) and keeps a per-frame quality figure.
//
// Conventions (COLMAP's, kept as read; layouts as in COLMAP 3.8's reconstruction I/O):
//   * An image's pose is camera_from_world: x_camera = R * x_world + t, R from the
//     quaternion qvec = (w, x, y, z), t = tvec. The camera centre in the world is -R^T t.
//   * Camera frame: x right, y down, z forward (the same as slowmark's core/camera.h).
//   * Pixels: COLMAP puts the image's upper-left corner at (0, 0), so the upper-left pixel's
//     centre is (0.5, 0.5). slowmark puts pixel centres at integers (core/camera.h).
//     points2d, ProjectColmap and the intrinsics (cx, cy) are in COLMAP's convention;
//     SlowmarkPixelFromColmap subtracts 0.5.
//   * Units: pixels for image coordinates and reprojection errors; the model's world unit
//     (arbitrary scale until aligned) for positions.
//   * Binary files are little-endian: cameras.bin, images.bin, points3D.bin.
//
// Errors: every reader throws slowmark::Error naming the file and, for text, the 1-based
// line and field ("images.txt:7: field 'qw': not a number"); for binary, the byte offset
// and field ("images.bin: byte 1234: field 'name': truncated"). Truncation, unknown camera
// models, wrong parameter counts, non-finite numbers, duplicate ids, references to missing
// cameras / images / points and trailing bytes are all errors. Counts in binary files are
// checked against the bytes left before anything is allocated.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace slowmark {

// One of COLMAP's camera models: its numeric id (binary files), name (text files) and
// parameter count. Ids 0..10: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV,
// OPENCV_FISHEYE, FULL_OPENCV, FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, THIN_PRISM_FISHEYE.
struct ColmapCameraModelInfo {
  int id;
  const char* name;
  int num_params;
};
std::optional<ColmapCameraModelInfo> FindColmapCameraModel(int id);
std::optional<ColmapCameraModelInfo> FindColmapCameraModel(const std::string& name);

struct ColmapCamera {
  uint32_t camera_id = 0;
  std::string model;           // COLMAP model name, e.g. "PINHOLE"
  int width = 0, height = 0;   // pixels, positive
  std::vector<double> params;  // in COLMAP's order, e.g. PINHOLE: fx, fy, cx, cy (pixels)
};

struct ColmapImage {
  uint32_t image_id = 0;
  Eigen::Quaterniond camera_from_world_rotation = Eigen::Quaterniond::Identity();  // unit
  Eigen::Vector3d camera_from_world_translation = Eigen::Vector3d::Zero();         // tvec
  uint32_t camera_id = 0;
  std::string name;                       // image path relative to COLMAP's image folder
  std::vector<Eigen::Vector2d> points2d;  // keypoints, pixels, COLMAP convention
  std::vector<int64_t> point3d_ids;       // per keypoint; -1 when it has no 3D point

  Eigen::Vector3d CenterInWorld() const;                 // -R^T t
  Eigen::Matrix3d WorldFromCameraRotation() const;       // R^T
  Eigen::Vector3d PointInCamera(const Eigen::Vector3d& point_in_world) const;  // R p + t
};

struct ColmapPoint3D {
  uint64_t point3d_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // position in the model's world frame
  std::array<uint8_t, 3> rgb{{0, 0, 0}};
  double error = 0;                               // COLMAP's mean reprojection error, pixels
  std::vector<std::pair<uint32_t, uint32_t>> track;  // (image_id, index into its points2d)
};

struct ColmapModel {
  std::map<uint32_t, ColmapCamera> cameras;
  std::map<uint32_t, ColmapImage> images;
  std::map<uint64_t, ColmapPoint3D> points;
};

// Reads the model in `dir`: the .bin files when cameras.bin, images.bin and points3D.bin
// all exist, else the three .txt files; Error naming the folder when neither set is
// complete. Checks that images name existing cameras, image keypoints name existing
// points, and tracks name existing images and keypoint indices.
ColmapModel ReadColmapModel(const std::filesystem::path& dir);

// The individual readers. ReadImages* checks camera ids against `cameras` when given;
// ReadPoints3D* checks tracks against `images` when given. Text: '#' lines and blank lines
// are skipped, except that the line after an image's line is always its POINTS2D line
// (possibly empty); an image's NAME is the rest of its line, so it may hold spaces.
std::map<uint32_t, ColmapCamera> ReadCamerasText(const std::filesystem::path& file);
std::map<uint32_t, ColmapCamera> ReadCamerasBinary(const std::filesystem::path& file);
std::map<uint32_t, ColmapImage> ReadImagesText(
    const std::filesystem::path& file, const std::map<uint32_t, ColmapCamera>* cameras = nullptr);
std::map<uint32_t, ColmapImage> ReadImagesBinary(
    const std::filesystem::path& file, const std::map<uint32_t, ColmapCamera>* cameras = nullptr);
std::map<uint64_t, ColmapPoint3D> ReadPoints3DText(
    const std::filesystem::path& file, const std::map<uint32_t, ColmapImage>* images = nullptr);
std::map<uint64_t, ColmapPoint3D> ReadPoints3DBinary(
    const std::filesystem::path& file, const std::map<uint32_t, ColmapImage>* images = nullptr);

// Writes cameras.txt, images.txt and points3D.txt into `dir` (created if needed), each
// atomically, in COLMAP's text layout with numbers that read back bit-exactly.
// Throws Error for what the text form cannot hold (unknown model, empty name or a name
// with a line break or surrounding spaces).
void WriteColmapModelText(const ColmapModel& model, const std::filesystem::path& dir);

}  // namespace slowmark
