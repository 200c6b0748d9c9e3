// slowmark poses: ground truth for real recordings (poses/).
//
//   slowmark poses colmap --recording R --out R2 [--align odometry|truth|none]
//       COLMAP (CPU SIFT, sequential matching, mapping) on R's images; R2 is R with x, y, yaw
//       from the aligned reconstruction, plus colmap/ (quality, 3D camera poses, model, log).
//   slowmark poses compare --estimate A.tum --reference B.tum
//       position error after a similarity alignment (for photo sets that are not a robot's).
#include <iostream>
#include <memory>

#include "core/error.h"
#include "core/geometry.h"
#include "poses/colmap_poses.h"
#include "poses/trajectory_compare.h"
#include "poses/tum.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ColmapArgs {
  std::string recording, out, align = "auto", init = "auto", colmap = "colmap", model, vocab_tree;
  int views = 4, overlap = 10, threads = -1;
  double view_fov_deg = 100, align_threshold = 1.0, tag_size = 0, odometry_anchor = 2.0;
  std::string tag_family = "tag36h11";
  bool keep_work = false, force = false, fix_intrinsics = false;
};

void RunColmapPoses(const ColmapArgs& args) {
  ColmapPosesOptions options;
  options.colmap = args.colmap;
  options.align = PoseAlignmentFromString(args.align);
  options.input.views = args.views;
  options.input.view_fov = args.view_fov_deg * kPi / 180;
  options.overlap = args.overlap;
  options.vocab_tree = args.vocab_tree;
  options.init = args.init;
  options.align_threshold = args.align_threshold;
  options.fix_intrinsics = args.fix_intrinsics;
  options.tags.tag_size = args.tag_size;
  options.odometry.anchor_distance = args.odometry_anchor;
  options.tags.detector.family = args.tag_family;
  options.num_threads = args.threads;
  options.model = args.model;
  options.keep_work = args.keep_work;
  options.overwrite = args.force;
  options.Check();
  const ColmapPosesReport report = ComputeColmapPoses(args.recording, args.out, options);
  Wrote() << "wrote " << args.out << "\n";
  report.Print(std::cout);
}

void AddColmap(CLI::App* group) {
  auto args = std::make_shared<ColmapArgs>();
  CLI::App* cmd = group->add_subcommand(
      "colmap",
      "Ground truth from COLMAP: reconstruct the recording's images (CPU SIFT, sequential\n"
      "matching, mapping; panoramas are cut into pinhole views), level the model with the\n"
      "cameras' mounting, align it in the plane to the odometry (or the truth), and write a\n"
      "new recording with x, y, yaw filled in. Needs `colmap` on PATH (./setup.sh installs it).\n"
      "Example: slowmark poses colmap --recording kitti --align truth --out kitti_colmap");
  Input(cmd->add_option("--recording", args->recording, "Input recording folder (never modified)"))
      ->required();
  Output(cmd->add_option("--out", args->out, "Output recording folder (must not exist, see --force)"))
      ->required();
  cmd->add_option("--align", args->align,
                  "What the model is aligned to: auto (odometry when the recording has it),\n"
                  "odometry, truth (the recording's own x,y,yaw, e.g. imported RTK GPS), tags\n"
                  "(metric scale from AprilTag boards of --tag-size; world frame of the lowest-id\n"
                  "tag: origin below it, x along its normal), none (COLMAP's scale; a warning)")
      ->check(CLI::IsMember({"auto", "odometry", "truth", "tags", "none"}))
      ->capture_default_str();
  cmd->add_option("--align-threshold", args->align_threshold,
                  "Residual of an alignment inlier, m (--align truth: RANSAC's threshold)")
      ->capture_default_str();
  cmd->add_option("--odometry-anchor", args->odometry_anchor,
                  "--align odometry: metres driven at the start whose odometry fixes the heading\n"
                  "and offset (odometry is exact at its start and drifts; the scale is the ratio\n"
                  "of path lengths)")
      ->capture_default_str();
  cmd->add_option("--tag-size", args->tag_size,
                  "--align tags: side of each tag's black border, m (scene.json's tag_size_m in\n"
                  "a simulated recording)");
  cmd->add_option("--tag-family", args->tag_family, "--align tags: the AprilTag family")
      ->capture_default_str();
  cmd->add_option("--views", args->views, "Panoramas: pinhole views cut per frame")
      ->capture_default_str();
  cmd->add_option("--view-fov", args->view_fov_deg,
                  "Panoramas: horizontal field of view of each view, degrees")
      ->capture_default_str();
  cmd->add_option("--overlap", args->overlap,
                  "Sequential matching: each frame is matched with this many following frames")
      ->capture_default_str();
  Input(cmd->add_option("--vocab-tree", args->vocab_tree,
                  "Loop detection with this COLMAP vocabulary tree file (none: no loop detection)"));
  cmd->add_option("--init", args->init,
                  "Mapper initialisation: auto (default, then forward-motion settings when under\n"
                  "half the images register), default, forward")
      ->check(CLI::IsMember({"auto", "default", "forward"}))
      ->capture_default_str();
  Input(cmd->add_option("--model", args->model,
                  "Use this existing COLMAP sparse model (cameras/images/points3D, .bin or .txt)\n"
                  "instead of running COLMAP; image names are the recording's file names"));
  cmd->add_option("--colmap", args->colmap, "The COLMAP executable")->capture_default_str();
  cmd->add_option("--threads", args->threads, "COLMAP threads (-1: all cores)")
      ->capture_default_str();
  cmd->add_flag("--fix-intrinsics", args->fix_intrinsics,
                "Hold recording.json's intrinsics fixed in bundle adjustment (default: COLMAP\n"
                "refines the focal length and distortion, starting from them)");
  cmd->add_flag("--keep-work", args->keep_work,
                "Keep COLMAP's database and image copies in <out>/colmap");
  cmd->add_flag("--force", args->force, "Replace the output folder if it exists");
  SetCallback(cmd, [args]() { RunColmapPoses(*args); });
}

struct CompareArgs {
  std::string estimate, reference, align = "similarity";
  double max_dt = 0.01;
};

void RunCompare(const CompareArgs& args) {
  TrajectoryCompareOptions options;
  options.align = args.align == "similarity" ? TrajectoryCompareOptions::Align::kSimilarity
                  : args.align == "rigid"    ? TrajectoryCompareOptions::Align::kRigid
                                             : TrajectoryCompareOptions::Align::kNone;
  options.max_time_difference = args.max_dt;
  const TrajectoryCompareReport report =
      CompareTrajectories(ReadTum(args.estimate), ReadTum(args.reference), options);
  report.Print(std::cout);
}

void AddCompare(CLI::App* group) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = group->add_subcommand(
      "compare",
      "Position error of a TUM trajectory against a reference, after a similarity (or rigid)\n"
      "alignment; poses are associated by time stamp.\n"
      "Example: slowmark poses compare --estimate R2/colmap/camera_poses.tum --reference gt.tum");
  Input(cmd->add_option("--estimate", args->estimate, "TUM trajectory to judge"))->required();
  Input(cmd->add_option("--reference", args->reference, "TUM reference trajectory (m)"))->required();
  cmd->add_option("--align", args->align, "similarity, rigid or none")
      ->check(CLI::IsMember({"similarity", "rigid", "none"}))
      ->capture_default_str();
  cmd->add_option("--max-dt", args->max_dt, "Largest time difference of an association, s")
      ->capture_default_str();
  SetCallback(cmd, [args]() { RunCompare(*args); });
}

}  // namespace

void AddPosesCommand(CLI::App& app) {
  CLI::App* group = app.add_subcommand(
      "poses", "Ground truth for real recordings: COLMAP poses aligned to odometry or truth");
  group->require_subcommand(1);
  AddColmap(group);
  AddCompare(group);
}

}  // namespace slowmark::cli
