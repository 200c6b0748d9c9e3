// slowmark export --tum: a recording's truth and odometry, and each estimator of an
// estimates.csv, as TUM trajectories (poses/tum.h), so that evo and other tools read them.
//
// Usage:
//   slowmark export --tum --recording REC [--estimates estimates.csv] --out DIR
//                   [--frame body|camera] [--force]
// Writes DIR/truth.tum, DIR/odometry.tum (when the recording has them) and one
// DIR/<estimator>.tum per estimator ('/' in a name becomes '_': landmark/3 -> landmark_3.tum).
// Times are the frames' t. Estimates have no heading: their rows carry the identity rotation
// at z = 0, so compare positions only (e.g. evo_ape tum truth.tum fused.tum -a
// --pose_relation trans_part).
#include <iostream>
#include <map>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/recording.h"
#include "localize/estimates.h"
#include "poses/tum.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ExportArgs {
  bool tum = false;
  std::string recording, estimates, out, frame = "body";
  bool force = false;
};

std::string TumFileName(const std::string& estimator) {
  std::string name = estimator;
  for (char& c : name)
    if (c == '/' || c == '\\' || c == ' ') c = '_';
  return name + ".tum";
}

std::vector<TumPose> GroundTrack(const Recording& rec, bool odometry, TrajectoryFrame frame) {
  std::vector<TumPose> poses;
  for (const FrameRecord& f : rec.frames) {
    const std::optional<Pose2>& p = odometry ? f.odom : f.truth;
    if (p)
      poses.push_back(TumFromGroundPose(f.t, *p, frame, rec.info.robot_from_camera,
                                        rec.info.camera_height));
  }
  return poses;
}

// Per estimator, its rows as TUM poses at the frames' times.
std::map<std::string, std::vector<TumPose>> EstimateTracks(const Recording& rec,
                                                           const std::string& file) {
  std::map<long, double> time_of;
  for (const FrameRecord& f : rec.frames) time_of[f.frame] = f.t;
  std::map<std::string, std::map<double, TumPose>> by_time;
  for (const Estimate& e : ReadEstimates(file)) {
    const auto t = time_of.find(e.frame);
    if (t == time_of.end())
      ThrowAt(file, 0, "frame",
              FrameNotInRecording(e.frame, rec) + " (estimates of another recording?)");
    TumPose p;
    p.t = t->second;
    p.position = Eigen::Vector3d(e.x, e.y, 0);
    if (!by_time[e.estimator].emplace(p.t, p).second)
      ThrowAt(file, 0, "estimator",
              "two rows for frame " + std::to_string(e.frame) + " and estimator '" +
                  e.estimator + "'");
  }
  std::map<std::string, std::vector<TumPose>> tracks;
  for (const auto& [name, rows] : by_time)
    for (const auto& [t, pose] : rows) tracks[name].push_back(pose);
  return tracks;
}

void RunExport(const ExportArgs& args) {
  if (!args.tum) throw UsageError("export: choose a format: --tum (the only one so far)");
  const TrajectoryFrame frame = TrajectoryFrameFromString(args.frame);
  ReadRecordingOptions read;
  read.check_images = false;
  const Recording rec = ReadRecording(args.recording, read);
  std::map<std::string, std::vector<TumPose>> estimates;
  if (!args.estimates.empty()) estimates = EstimateTracks(rec, args.estimates);

  AtomicDirectory out(args.out, args.force);
  const std::string what = frame == TrajectoryFrame::kBody
                               ? "robot body poses (x forward, z up) in the world, z up"
                               : "camera poses (z forward, y down) in the world, z up";
  std::vector<std::string> lines;
  const auto write = [&](const std::string& name, const std::vector<TumPose>& poses,
                         const std::string& comment) {
    WriteTum(out.path() / name, poses, comment);
    lines.push_back(name + ": " + std::to_string(poses.size()) + " poses");
  };
  const std::vector<TumPose> truth = GroundTrack(rec, false, frame);
  if (!truth.empty()) write("truth.tum", truth, "slowmark truth of " + rec.dir.string() + ": " + what);
  const std::vector<TumPose> odometry = GroundTrack(rec, true, frame);
  if (!odometry.empty())
    write("odometry.tum", odometry, "slowmark odometry of " + rec.dir.string() + ": " + what);
  for (const auto& [name, poses] : estimates)
    write(TumFileName(name), poses,
          "slowmark estimator " + name + ": positions only (identity rotation, z = 0)");
  if (lines.empty())
    throw Error(args.recording + ": nothing to export: no truth, no odometry" +
                (args.estimates.empty() ? std::string(" (and no --estimates)")
                                        : std::string(", no estimates")));
  out.Commit();
  Wrote() << "wrote " << args.out << ":\n";
  for (const std::string& line : lines) std::cout << "  " << line << "\n";
  if (truth.empty()) std::cout << "  (no truth in the recording: no truth.tum)\n";
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Export trajectories for other tools. --tum writes TUM files ('t x y z qx qy qz qw', s and\n"
      "m) that evo reads: truth.tum, odometry.tum and one <estimator>.tum per estimator of an\n"
      "estimates.csv (positions only, identity rotation).\n"
      "\n"
      "Example:\n"
      "  slowmark export --tum --recording garden --estimates run/estimates.csv --out tum\n"
      "  evo_ape tum tum/truth.tum tum/fused.tum --pose_relation trans_part");
  cmd->add_flag("--tum", args->tum, "Write TUM trajectories")->required();
  Input(cmd->add_option("--recording", args->recording, "Recording folder (times, truth, odometry)"))
      ->required();
  Input(cmd->add_option("--estimates", args->estimates,
                  "estimates.csv of `slowmark localize` on this recording"));
  Output(cmd->add_option("--out", args->out, "Output folder (must not exist, see --force)"))->required();
  cmd->add_option("--frame", args->frame,
                  "Truth and odometry as the robot's body poses (z = 0) or the camera's (at its "
                  "height, through the mounting)")
      ->check(CLI::IsMember({"body", "camera"}))
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "Replace the output folder if it exists");
  SetCallback(cmd, [args]() { RunExport(*args); });
}

}  // namespace slowmark::cli
