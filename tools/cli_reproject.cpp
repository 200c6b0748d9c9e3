// slowmark reproject: converts a recording between camera models (core/reproject.h).
#include <iostream>
#include <memory>

#include "core/error.h"
#include "core/geometry.h"
#include "core/reproject.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ReprojectArgs {
  std::string recording, out, to = "panorama";
  double fov_deg = 0, elevation_deg = 0;
  int width = 0, height = 0, jpeg_quality = 95;
  std::vector<double> yaws_deg = {0.0};
  bool png = false, force = false;
};

void RunReproject(const ReprojectArgs& args) {
  constexpr double kDeg = kPi / 180.0;
  ReprojectOptions options;
  options.to = CameraModelTypeFromString(args.to);
  options.width = args.width;
  options.height = args.height;
  options.fov = args.fov_deg * kDeg;
  options.elevation = args.elevation_deg * kDeg;
  options.yaws.clear();
  for (double y : args.yaws_deg) options.yaws.push_back(y * kDeg);
  options.overwrite = args.force;
  options.image_extension = args.png ? ".png" : ".jpg";
  options.jpeg_quality = args.jpeg_quality;
  options.Check();
  const ReprojectReport report = ReprojectRecording(args.recording, args.out, options);
  const CameraModel& c = report.camera;
  Wrote() << "wrote " << args.out << ": " << report.frames << " frames, " << report.views
            << (report.views == 1 ? " view" : " views") << " of " << ToString(c.type) << " "
            << c.width << "x" << c.height << "\n";
  if (report.truth_copied) std::cout << "truth.csv: copied (boxes mapped exactly)\n";
  if (!report.truth_note.empty()) std::cout << report.truth_note << "\n";
}

}  // namespace

void AddReprojectCommand(CLI::App& app) {
  auto args = std::make_shared<ReprojectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproject",
      "Convert a recording between camera models (input panorama, pinhole or fisheye; output\n"
      "panorama or pinhole) through the mounting in recording.json: e.g. unwrap an upward\n"
      "fisheye into a panorama, or cut pinhole views for photogrammetry.");
  Input(cmd->add_option("--recording", args->recording, "Input recording folder"))->required();
  Output(cmd->add_option("--out", args->out, "Output recording folder (must not exist, see --force)"))
      ->required();
  cmd->add_option("--to", args->to, "Output camera model")
      ->check(CLI::IsMember({"panorama", "pinhole"}))
      ->capture_default_str();
  cmd->add_option("--fov", args->fov_deg,
                  "Degrees: panorama vertical FOV (default 60), pinhole horizontal (default 90)");
  cmd->add_option("--elevation", args->elevation_deg,
                  "Degrees: panorama latitude of the middle row, or pinhole pitch up (default 0)");
  cmd->add_option("--width", args->width, "Output width, pixels (default 1440 / 640)");
  cmd->add_option("--height", args->height, "Output height, pixels (default 240 / 480)");
  cmd->add_option("--yaw", args->yaws_deg,
                  "Degrees CCW from forward; pinhole: repeat for one view per yaw (default 0)")
      ->expected(1, -1);
  cmd->add_flag("--png", args->png, "Write lossless PNG images instead of JPEG");
  cmd->add_option("--jpeg-quality", args->jpeg_quality, "JPEG quality 1..100")
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "Replace the output folder if it exists");
  SetCallback(cmd, [args]() { RunReproject(*args); });
}

}  // namespace slowmark::cli
