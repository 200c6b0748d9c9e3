// Import of a real camera's frames into a recording (issue 23 §1; `slowmark import`).
//
// Why: every other verb reads a recording (core/recording.h). A real camera gives a folder
// of photos or a video, a calibration, perhaps wheel odometry and a reference trajectory
// (RTK GPS, motion capture); ImportRecording turns those into a recording folder.
//
// Stages, in order:
//   1. inputs: the images of a folder in name order (png, jpg, jpeg, bmp, tif, tiff; case
//      insensitive), or the frames of a video through cv::VideoCapture;
//   2. selection: input indices start, start + every, ... below end, at most max_frames;
//      a frame's id in the recording is its input index (0-based), so gaps show the step;
//   3. times (s): a timestamps file (one per input image), the video's own time stamps
//      (CAP_PROP_POS_MSEC), or index / fps. They must strictly increase;
//   4. camera: a spec string or a calibration file, at the images' size (all images must have
//      one size); mounting camera_in_robot from the height and pitch;
//   5. images: copied byte for byte or hard-linked (image folders, only headers are read, so
//      linking runs at hundreds of frames per second), or encoded (video frames);
//   6. odometry and truth: SE(2)-interpolated at each frame's time; frames outside a file's
//      time span keep empty poses (never extrapolated), counted in the report's warnings;
//   7. commit: RecordingWriter renames its temporary folder into place (atomic).
// Errors are slowmark::Error naming the file, and the 1-based line and field where there is
// one; option mistakes are UsageError.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/geometry.h"
#include "poses/camera_spec.h"
#include "poses/pose_file.h"
#include "poses/tum.h"

namespace slowmark {

struct ImportOptions {
  // Input: exactly one of the two.
  std::filesystem::path images_dir;  // folder of photos, imported in name order
  std::filesystem::path video_file;  // a video OpenCV's videoio can read
  // Selection, in input frame indices (0-based).
  long every = 1;       // keep every N-th input frame (>= 1); max 1000000
  long start = 0;       // first input frame considered (>= 0)
  long end = -1;        // one past the last input frame considered; -1: to the end
  long max_frames = 0;  // stop after this many imported frames; 0: no limit (max 1000000)
  // Times: a timestamps file, or fps, or (videos only) neither: the video's own time stamps.
  std::filesystem::path timestamps_file;  // one time (s) per input frame; or a CSV with a 't' column
  double fps = 0;                         // Hz; t = index / fps; 0: not given
  // Camera: exactly one of the two.
  std::string camera;  // "pinhole:fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]" (px; OpenCV's distortion),
                       // "fisheye:fx,fy,cx,cy,k1,k2,k3,k4" (cv::fisheye),
                       // "panorama:VFOV_DEG[,ELEVATION_DEG]"
  std::filesystem::path calibration_file;   // OpenCV calibration YAML/XML, or COLMAP cameras.txt
  double camera_height = 0.3;  // m, optical centre above the ground
  double camera_pitch = 0;     // rad, camera tilted up from the robot's forward axis (pi/2: up)
  // Poses.
  std::filesystem::path odometry_file;  // CSV t,x,y,yaw (header) or TUM; empty: none
  TrajectoryFrame odometry_frame = TrajectoryFrame::kBody;  // TUM odometry: body or camera poses
  std::filesystem::path truth_file;     // TUM; empty: no truth
  TrajectoryFrame truth_frame = TrajectoryFrame::kBody;
  // Output.
  bool link = false;         // hard-link the images instead of copying (image folders only)
  bool overwrite = false;    // replace an existing output folder
  std::string video_image_extension = ".jpg";  // video frames: ".jpg" or ".png"
  int jpeg_quality = 95;     // 1..100, video frames as JPEG

  void Check() const;  // throws UsageError naming the field
};

struct ImportReport {
  std::filesystem::path out_dir;
  long input_frames = 0;       // images in the folder / frames read from the video
  long frames = 0;             // frames imported
  CameraModel camera;
  std::string time_source;     // "timestamps file", "video time stamps" or "fps"
  double first_t = 0, last_t = 0;  // s
  double frame_rate = 0;       // Hz, written to recording.json
  bool linked = false;
  bool has_odometry = false;
  long odometry_frames = 0;    // frames given an odometry pose
  bool has_truth = false;
  long truth_frames = 0;       // frames given a truth pose
  double seconds = 0;          // wall time of the import
  std::vector<std::string> warnings;

  void Print(std::ostream& out) const;  // a few readable lines, warnings last
};

// Runs the stages above and writes the recording at out_dir. Calls options.Check() first.
ImportReport ImportRecording(const ImportOptions& options, const std::filesystem::path& out_dir);

// ---------------------------------------------------------------------------------------
// The pieces, public for tests and for other importers: the pose and timestamp files
// (poses/pose_file.h), the camera specs and calibration files (poses/camera_spec.h), and:

// Image files of a folder in name order (the extensions above); Error when none.
std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& dir);

}  // namespace slowmark
