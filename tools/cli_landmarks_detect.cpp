// slowmark landmarks detect and views: the trained detector over a recording. detect writes
// detections.csv (one best box per landmark and frame, kept at the calibrated threshold) and a
// contact sheet; views cuts each detection's view (ICIAP §3.3, landmarks/views.h) into one view
// stream per landmark.
#include <filesystem>
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/recording.h"
#include "landmarks/detection_sheet.h"
#include "landmarks/detections.h"
#include "landmarks/detector.h"
#include "landmarks/views.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct DetectArgs {
  std::string recording, detector, out, sheet;
  DetectRecordingOptions options;
  DetectionSheetOptions sheet_options;
};

void RunDetect(const DetectArgs& a) {
  a.sheet_options.Check();
  if (!a.sheet.empty()) CheckImageOutput("--sheet", a.sheet);
  const Recording recording = ReadRecording(a.recording);
  const LandmarkDetector detector = LandmarkDetector::Load(a.detector);
  const std::vector<DetectionRow> rows = DetectRecording(recording, detector, a.options);
  WriteDetections(a.out, rows);
  Wrote() << "wrote " << a.out << ": " << rows.size() << " detections over " << recording.frames.size() << " frames\n";
  if (a.sheet.empty()) return;
  const std::filesystem::path truth_csv = recording.dir / "truth.csv";
  const std::vector<TruthRow> truth = std::filesystem::exists(truth_csv) ? ReadTruth(truth_csv) : std::vector<TruthRow>{};
  WriteImageAtomic(a.sheet, DetectionSheet(recording, rows, truth, a.sheet_options));
  Wrote() << "wrote " << a.sheet << " (" << a.sheet_options.frames << " frames; white: truth boxes)\n";
}

// ---------------------------------------------------------------------------------------
struct ViewsArgs {
  std::string recording, detector, detections, out;
  ViewOptions options;
};

void RunViews(const ViewsArgs& a) {
  a.options.Check();
  const Recording recording = ReadRecording(a.recording);
  const LandmarkDetector detector = LandmarkDetector::Load(a.detector);
  std::vector<DetectionRow> detections;
  if (a.detections.empty()) {
    DetectRecordingOptions d;
    d.threads = a.options.threads;
    detections = DetectRecording(recording, detector, d);
  } else {
    detections = ReadDetections(a.detections);
  }
  const std::vector<ViewStream> streams = ExtractViewStreams(recording, detections, detector, a.options);
  WriteViewStreams(a.out, recording, streams);
  for (const ViewStream& s : streams)
    std::cout << "landmark " << s.landmark << ": " << s.views.size() << " views in "
              << (s.sequences.empty() ? 0 : s.sequences.back() + 1) << " sequences (view box " << s.view_w << " x "
              << s.view_h << " px)\n";
  Wrote() << "wrote " << a.out << "\n";
}

}  // namespace

void AddLandmarksDetectCommands(CLI::App* group) {
  auto x = std::make_shared<DetectArgs>();
  CLI::App* detect = group->add_subcommand(
      "detect", "Detect the landmarks in every frame: one best box per landmark per frame, kept when its\n"
                "score reaches the calibrated threshold. Writes detections.csv: frame,landmark,x,y,w,h,score.");
  Input(detect->add_option("--recording", x->recording, "Recording folder"))->required();
  Input(detect->add_option("--detector", x->detector, "Detector folder (landmarks train)"))->required();
  Output(detect->add_option("--out", x->out, "detections.csv to write"))->required();
  detect->add_flag("--all", x->options.all, "Also write the best box below the threshold");
  detect->add_option("--threads", x->options.threads, "Worker threads (0 = all)")->capture_default_str();
  Output(detect->add_option("--sheet", x->sheet, "Also draw the detections on evenly spaced frames into this PNG "
                                          "(with the truth boxes in white when the recording has truth.csv)"));
  detect->add_option("--sheet-frames", x->sheet_options.frames, "Frames on the --sheet")->capture_default_str();
  SetCallback(detect, [x]() { RunDetect(*x); });

  auto v = std::make_shared<ViewsArgs>();
  CLI::App* views = group->add_subcommand(
      "views", "Extract landmark views (ICIAP §3.3): each detection grown to its landmark's largest\n"
               "training box, cropped across the seam, resized to 120x120; one view stream per landmark.");
  Input(views->add_option("--recording", v->recording, "Recording folder"))->required();
  Input(views->add_option("--detector", v->detector, "Detector folder (view box sizes)"))->required();
  Input(views->add_option("--detections", v->detections, "detections.csv (default: detect now)"));
  Output(views->add_option("--out", v->out, "View stream folder to write"))->required();
  views->add_option("--size", v->options.size, "View side, px")->capture_default_str();
  views->add_flag("--colour", v->options.colour, "BGR views (default grey)");
  views->add_option("--max-gap", v->options.max_sequence_gap, "Frames between views of one sequence")->capture_default_str();
  views->add_option("--threads", v->options.threads, "Worker threads (0 = all)")->capture_default_str();
  SetCallback(views, [v]() { RunViews(*v); });
}

}  // namespace slowmark::cli
