// A recording: the folder every slowmark stage reads (docs/design.md §4, docs/formats.md).
//
//   recording.json  format_version, camera model + intrinsics, camera_in_robot mounting,
//                   frame rate, units, how it was made ("source")
//   frames.csv      frame,t,image,x,y,yaw[,odom_x,odom_y,odom_yaw][,zone]
//                   truth columns x,y,yaw may be empty (no ground truth) but all three
//                   together; odometry likewise.
//   images/         one image per frame, named in frames.csv (relative to the folder)
//   truth.csv       optional, simulated recordings: see core/truth.h
//
// Contract: ReadRecording() validates everything up front and throws slowmark::Error naming
// the file, the 1-based line and the field of the first problem. Frame ids are unique and
// increasing, t strictly increasing. RecordingWriter writes into a temporary sibling folder
// and renames it into place on Commit(): an interrupted run leaves nothing half-written.
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image_file.h"
#include "core/geometry.h"

namespace slowmark {

class AtomicDirectory;

constexpr int kRecordingFormatVersion = 1;

struct RecordingInfo {
  int format_version = kRecordingFormatVersion;
  CameraModel camera;                    // model, intrinsics and image size
  // Mounting: camera_in_robot. Rotation that takes camera-frame vectors to the robot frame,
  // and the optical centre's height above the ground (m).
  Eigen::Matrix3d robot_from_camera = CameraFromRobotForward().transpose();
  double camera_height = 0.3;            // m above ground
  double frame_rate = 5.0;               // Hz
  nlohmann::json source = nlohmann::json::object();  // how it was made (tool, options, seed)

  nlohmann::json ToJson() const;
  // Validates every field (format_version must be kRecordingFormatVersion; the rotation must
  // be a proper rotation; units must be m and rad). Errors name `file` and the field; the
  // line is added by ReadRecordingInfo(), which knows the text.
  static RecordingInfo FromJson(const nlohmann::json& j, const std::string& file);
};

// Reads and validates <dir>/recording.json; errors name the file, the 1-based line of the
// offending key (or of a JSON syntax error) and the field.
RecordingInfo ReadRecordingInfo(const std::filesystem::path& dir);

struct FrameRecord {
  long frame = 0;                 // frame id, unique and increasing
  double t = 0;                   // s, strictly increasing
  std::string image;              // path relative to the recording folder, e.g. images/000000.jpg
  std::optional<Pose2> truth;     // robot_in_world, if known
  std::optional<Pose2> odom;      // odometry pose, if recorded
  std::string zone;               // zone name, empty when the recording has no zone column
};

struct Recording {
  std::filesystem::path dir;
  RecordingInfo info;
  std::vector<FrameRecord> frames;
  bool has_odometry = false;      // frames.csv has odom_* columns
  bool has_zones = false;         // frames.csv has a zone column
  bool has_truth_file = false;    // truth.csv exists

  std::filesystem::path ImagePath(size_t index) const;
  // Loads frame `index` as 8-bit BGR; throws Error (file named) when unreadable or of the
  // wrong size.
  cv::Mat LoadImage(size_t index) const;
  // Is `frame` a frame id of this recording?
  bool HasFrame(long frame) const;
};

// The message of a frame id the recording lacks: "frame <id> is not in the recording <dir>".
std::string FrameNotInRecording(long frame, const Recording& recording);
// Checks that every frame id of a table read from `file` (row i on line i + 2, after the
// header) is a frame of the recording; throws Error naming the file, the line and field
// 'frame' with FrameNotInRecording's message for the first that is not.
void CheckFramesInRecording(const std::vector<long>& frames, const std::string& file, const Recording& recording);

struct ReadRecordingOptions {
  bool check_images = true;    // open every image header and check its size (slower)
  bool decode_images = false;  // also decode every image fully, in parallel (slowest; finds
                               // truncated files); implies check_images
  bool check_truth = true;     // parse truth.csv when present and check its frame ids
  void Check() const {}
};

Recording ReadRecording(const std::filesystem::path& dir, const ReadRecordingOptions& options = {});

struct RecordingWriterOptions {
  bool overwrite = false;              // replace an existing folder at Commit()
  std::string image_extension = ".jpg";  // ".jpg" or ".png"
  int jpeg_quality = 95;               // 1..100
  void Check() const;
};

class RecordingWriter {
 public:
  // Fails at once (Error) when `dir` exists and overwrite is false.
  RecordingWriter(const std::filesystem::path& dir, RecordingInfo info,
                  RecordingWriterOptions options = {});
  ~RecordingWriter();  // removes the temporary folder unless committed
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Thread-safe. Writes images/<frame, 6 digits><ext> and returns that relative name.
  // The image must be 8-bit, 1 or 3 channels, and of the camera's size (else Error).
  std::string WriteImage(long frame, const cv::Mat& image);
  // Thread-safe. Copies the encoded file `source` byte for byte (or, with link = true,
  // hard-links it: same inode, source and folder must share a file system) to
  // images/<frame, 6 digits><source's extension, lower case> and returns that relative name.
  // Only the header is read (ImageFileSize): Error naming `source` when it is unreadable or
  // not of the camera's size.
  std::string AddImageFile(long frame, const std::filesystem::path& source, bool link);
  // Writes an extra file (relative path, e.g. "truth.csv" or "pinhole/000001.jpg") into
  // the temporary folder; thread-safe.
  void WriteFile(const std::string& relative, const std::string& content);
  void WriteImageFile(const std::string& relative, const cv::Mat& image);
  // Validates (as ReadRecording would: non-empty, ids and times increasing, every image
  // written, odometry/zones only when declared) and writes frames.csv + recording.json, then
  // renames the folder into place. Throws Error and leaves nothing behind on failure.
  void Commit(const std::vector<FrameRecord>& frames, bool has_odometry, bool has_zones);

  const std::filesystem::path& temp_dir() const { return temp_dir_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path temp_dir_;
  RecordingInfo info_;
  RecordingWriterOptions options_;
  bool committed_ = false;
  std::unique_ptr<AtomicDirectory> folder_;
  std::mutex mutex_;  // guards folder creation inside temp_dir_
};

}  // namespace slowmark
