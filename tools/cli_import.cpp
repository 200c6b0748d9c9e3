// slowmark import: a real camera's frames in, a recording out (poses/recording_import.h).
//
// Usage:
//   slowmark import --images DIR  --out REC (--fps HZ | --timestamps FILE)
//                   (--camera SPEC | --calibration FILE) [options]
//   slowmark import --video FILE  --out REC (--camera SPEC | --calibration FILE) [options]
//
// Examples:
//   # KITTI's left camera (P0 of calib.txt), 10 Hz, images hard-linked:
//   slowmark import --images kitti_seq2/image_l --fps 10 --link --out kitti
//       --camera pinhole:718.856,718.856,607.1928,185.2157 --height 1.65
//   # A mower's upward fisheye video, every 3rd frame, with wheel odometry and RTK truth:
//   slowmark import --video mow.mp4 --every 3 --calibration fisheye.yml --pitch 90
//       --height 0.35 --odometry wheels.csv --truth rtk.tum --out mow1
//   # Truth from camera poses (z forward, y down), as KITTI or COLMAP write them:
//   slowmark import ... --truth poses.tum --truth-frame camera
#include <iostream>
#include <memory>

#include "core/error.h"
#include "core/geometry.h"
#include "poses/recording_import.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ImportArgs {
  ImportOptions options;
  std::string images, video, timestamps, calibration, odometry, truth, out;
  std::string odometry_frame = "body", truth_frame = "body";
  double pitch_deg = 0;
  bool png = false;
};

void RunImport(ImportArgs args) {
  ImportOptions& o = args.options;
  o.images_dir = args.images;
  o.video_file = args.video;
  o.timestamps_file = args.timestamps;
  o.calibration_file = args.calibration;
  o.odometry_file = args.odometry;
  o.truth_file = args.truth;
  o.odometry_frame = TrajectoryFrameFromString(args.odometry_frame);
  o.truth_frame = TrajectoryFrameFromString(args.truth_frame);
  o.camera_pitch = args.pitch_deg * kPi / 180.0;
  o.video_image_extension = args.png ? ".png" : ".jpg";
  o.Check();
  const ImportReport report = ImportRecording(o, args.out);
  report.Print(std::cout);
}

}  // namespace

void AddImportCommand(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Import a real camera's recording: a folder of photos (in name order) or a video, with\n"
      "its camera, mounting, times, and optionally wheel odometry and a reference trajectory.\n"
      "Writes a recording folder (docs/formats.md) atomically.\n"
      "\n"
      "Examples:\n"
      "  slowmark import --images kitti_seq2/image_l --fps 10 --link --height 1.65 \\\n"
      "      --camera pinhole:718.856,718.856,607.1928,185.2157 --out kitti\n"
      "  slowmark import --video mow.mp4 --every 3 --calibration fisheye.yml --pitch 90 \\\n"
      "      --odometry wheels.csv --truth rtk.tum --out mow1");
  ImportOptions& o = args->options;
  auto* input = cmd->add_option_group("input", "Exactly one input");
  Input(input->add_option("--images", args->images,
                    "Folder of photos (png, jpg, jpeg, bmp, tif), imported in name order; "
                    "every image must have one size"));
  Input(input->add_option("--video", args->video, "A video file read through OpenCV's videoio"));
  input->require_option(1);
  Output(cmd->add_option("--out", args->out, "Output recording folder (must not exist, see --force)"))
      ->required();

  cmd->add_option("--every", o.every, "Keep every N-th input frame")->capture_default_str();
  cmd->add_option("--start", o.start, "First input frame (0-based index in name/video order)")
      ->capture_default_str();
  cmd->add_option("--end", o.end, "One past the last input frame; -1: to the end")
      ->capture_default_str();
  cmd->add_option("--max-frames", o.max_frames, "Import at most this many frames; 0: all")
      ->capture_default_str();

  Input(cmd->add_option("--timestamps", args->timestamps,
                  "Times, s: one per input image (per line, '#' comments), or a CSV with a "
                  "header holding a 't' column (e.g. an odometry file with one row per image)"));
  cmd->add_option("--fps", o.fps,
                  "Frame rate, Hz: input frame i is at t = i / fps (s). Videos default to their "
                  "own time stamps");

  cmd->add_option("--camera", o.camera,
                  "Camera model and intrinsics (pixels; the image size comes from the images):\n"
                  "  pinhole:fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]  (OpenCV's lens distortion)\n"
                  "  fisheye:fx,fy,cx,cy,k1,k2,k3,k4        (cv::fisheye)\n"
                  "  panorama:VFOV_DEG                      (equirectangular, 360 deg wide)");
  Input(cmd->add_option("--calibration", args->calibration,
                  "Calibration file instead of --camera: OpenCV's calibration YAML/XML "
                  "(camera_matrix, distortion_coefficients, image_width/height; fisheye_model: 1 "
                  "for cv::fisheye), or a COLMAP cameras.txt"));
  cmd->add_option("--height", o.camera_height, "Camera height above the ground, m")
      ->capture_default_str();
  cmd->add_option("--pitch", args->pitch_deg,
                  "Camera pitch, degrees up from the robot's forward axis (-15: looking down; "
                  "90: looking straight up, e.g. an upward fisheye)")
      ->capture_default_str();

  Input(cmd->add_option("--odometry", args->odometry,
                  "Wheel odometry: a CSV with header t,x,y,yaw (s, m, m, rad) or a TUM file; "
                  "interpolated in SE(2) at each frame's time, empty outside its time span"));
  cmd->add_option("--odometry-frame", args->odometry_frame,
                  "TUM odometry poses are the robot's body (x forward, z up) or the camera's "
                  "(z forward, y down)")
      ->check(CLI::IsMember({"body", "camera"}))
      ->capture_default_str();
  Input(cmd->add_option("--truth", args->truth,
                  "Reference trajectory, TUM 't x y z qx qy qz qw' (s, m; world z up), e.g. "
                  "RTK GPS or motion capture; projected to (x, y, yaw) on the ground"));
  cmd->add_option("--truth-frame", args->truth_frame,
                  "The truth poses are the robot's body (x forward, z up) or the camera's "
                  "(z forward, y down, as KITTI and COLMAP write them; the mounting applies)")
      ->check(CLI::IsMember({"body", "camera"}))
      ->capture_default_str();

  cmd->add_flag("--link", o.link,
                "Hard-link the images instead of copying them (same file system; image "
                "folders only)");
  cmd->add_flag("--png", args->png, "Video frames: write lossless PNG instead of JPEG");
  cmd->add_option("--jpeg-quality", o.jpeg_quality, "Video frames: JPEG quality 1..100")
      ->capture_default_str();
  cmd->add_flag("--force", o.overwrite, "Replace the output folder if it exists");
  SetCallback(cmd, [args]() { RunImport(*args); });
}

}  // namespace slowmark::cli
