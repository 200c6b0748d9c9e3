// slowmark anchors: AprilTag anchors over a recording, with tracker gap filling
// (anchors/anchor_track.h), written as anchors.csv (anchors/anchors_csv.h).
#include <iostream>
#include <memory>

#include "anchors/anchor_track.h"
#include "anchors/apriltag_detector.h"
#include "core/error.h"
#include "core/recording.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct AnchorsArgs {
  std::string recording, out;
  AprilTagOptions tag;
  AnchorTrackOptions track;
  bool no_track = false;
  bool no_refine_edges = false;
};

void RunAnchors(const AnchorsArgs& args) {
  AprilTagOptions tag = args.tag;
  tag.refine_edges = !args.no_refine_edges;
  tag.Check();
  AnchorTrackOptions track = args.track;
  track.track = !args.no_track;
  track.Check();
  const Recording recording = ReadRecording(args.recording);
  AnchorTrackReport report;
  const std::vector<AnchorRow> rows = TrackAnchors(
      recording, [tag]() { return std::make_unique<AprilTagDetector>(tag); }, track, &report);
  WriteAnchors(args.out, rows);
  Wrote() << "wrote " << args.out << ": " << rows.size() << " rows over " << report.frames << " frames ("
            << report.detections << " from the detector, " << report.tracked << " from the tracker";
  if (track.track) std::cout << "; " << report.gaps << " gaps, " << report.fills_rejected << " fills dropped for drift";
  std::cout << ")\n";
}

}  // namespace

void AddAnchorsCommand(CLI::App& app) {
  auto args = std::make_shared<AnchorsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "anchors",
      "Detect the AprilTag anchors in every frame of a recording and fill the detector's gaps\n"
      "with an OpenCV tracker (forwards and backwards, verified against the next detection).\n"
      "Writes anchors.csv: frame,id,x,y,w,h,source,score,corners (source = detector | tracker;\ncorners: the tag's four corners, detector rows only).");
  Input(cmd->add_option("--recording", args->recording, "Recording folder"))->required();
  Output(cmd->add_option("--out", args->out, "Output anchors.csv"))->required();
  cmd->add_option("--family", args->tag.family, "AprilTag family")
      ->check(CLI::IsMember({"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12"}))
      ->capture_default_str();
  cmd->add_option("--decimation", args->tag.decimation, "libapriltag quad decimation (>= 1)")->capture_default_str();
  cmd->add_option("--blur", args->tag.blur, "Gaussian blur before the quad search, px")->capture_default_str();
  cmd->add_option("--min-margin", args->tag.min_decision_margin, "Drop detections below this decision margin")
      ->capture_default_str();
  cmd->add_option("--upsample", args->tag.upsample, "Upsample frames by this factor before detection (1..4)")
      ->capture_default_str();
  cmd->add_option("--max-hamming", args->tag.max_hamming,
                  "Bit errors corrected when decoding a tag (0..2; more finds damaged or blurred tags and\n"
                  "risks wrong ids)")
      ->check(CLI::Range(0, 2))
      ->capture_default_str();
  cmd->add_flag("--no-refine-edges", args->no_refine_edges,
                "Keep libapriltag's quad corners as fitted (no edge refinement; libapriltag's test\n"
                "references are made so)");
  cmd->add_flag("--no-track", args->no_track, "Detector rows only, no tracker gap filling");
  cmd->add_option("--tracker", args->track.tracker, "Gap-filling tracker")
      ->check(CLI::IsMember({"csrt", "kcf"}))
      ->capture_default_str();
  cmd->add_option("--max-gap", args->track.max_gap, "Longest gap between detections to fill, frames")
      ->capture_default_str();
  cmd->add_option("--max-extension", args->track.max_extension,
                  "Unverified fill past a track's ends or into longer gaps, frames")
      ->capture_default_str();
  cmd->add_option("--min-end-iou", args->track.min_end_iou,
                  "A fill must meet the closing detection with at least this IoU")
      ->capture_default_str();
  cmd->add_option("--threads", args->track.threads, "Worker threads (0 = all)")->capture_default_str();
  SetCallback(cmd, [args]() { RunAnchors(*args); });
}

}  // namespace slowmark::cli
