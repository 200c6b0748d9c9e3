// slowmark landmarks label: every frame where the landmark's anchor is known and its region
// lies in the image, then, with odometry, the far views around them (landmarks/labels.h,
// landmarks/odometry_fill.h); labels.csv with one verdict per landmark, YOLO and COCO exports.
#include <filesystem>
#include <iostream>
#include <memory>

#include "anchors/anchors_csv.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/recording.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_check.h"
#include "landmarks/odometry_fill.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct LabelArgs {
  std::string recording, anchors, landmarks, out, yolo, coco;
  bool odometry_fill = true;
  OdometryFillOptions fill;
};

void RunLabel(const LabelArgs& a) {
  const Recording recording = ReadRecording(a.recording);
  const std::vector<AnchorRow> anchors = ReadAnchors(a.anchors);
  const std::vector<LandmarkSpec> specs = ReadLandmarks(a.landmarks);
  if (specs.empty()) throw Error(a.landmarks + ": no landmarks defined");
  LabelReport report;
  std::vector<LabelRow> labels = GenerateLabels(recording, anchors, specs, &report);
  std::cout << report.BriefReport();
  if (a.odometry_fill && !recording.has_odometry)
    std::cout << "no odometry fill: the recording has no odometry (frames.csv odom_*)\n";
  if (a.odometry_fill && recording.has_odometry) {
    OdometryFillReport fill;
    labels = FillLabelsByOdometry(recording, labels, a.fill, &fill);
    std::cout << fill.BriefReport();
  }
  // One verdict per landmark, printed and stored beside the labels (<labels stem>.check.json).
  nlohmann::json checks = nlohmann::json::array();
  for (const LandmarkSpec& s : specs) {
    const LabelCheck check = CheckLabels(recording, labels, s.id);
    std::cout << check.verdict.Line("label", s.id, s.name) << "\n";
    checks.push_back(check.ToJson());
  }
  WriteLabels(a.out, labels);
  std::filesystem::path check_file = a.out;
  check_file.replace_extension(".check.json");
  WriteFileAtomic(check_file, nlohmann::json{{"landmarks", checks}}.dump(2) + "\n");
  Wrote() << "wrote " << a.out << ": " << labels.size() << " labels (verdicts in " << check_file.string() << ")\n";
  if (!a.yolo.empty()) {
    ExportYolo(recording, labels, specs, a.yolo);
    Wrote() << "wrote YOLO labels to " << a.yolo << "\n";
  }
  if (!a.coco.empty()) {
    ExportCoco(recording, labels, specs, a.coco);
    Wrote() << "wrote COCO annotations to " << a.coco << "\n";
  }
}

}  // namespace

void AddLandmarksLabelCommand(CLI::App* group) {
  auto l = std::make_shared<LabelArgs>();
  CLI::App* label = group->add_subcommand(
      "label", "Label every frame where the landmark's anchor is known and its region lies in the image,\n"
               "then (with odometry) the far views around them. Writes labels.csv:\n"
               "frame,landmark,x,y,w,h,source (detector|tracker|odometry); optional YOLO and COCO export.");
  Input(label->add_option("--recording", l->recording, "Recording folder"))->required();
  Input(label->add_option("--anchors", l->anchors, "anchors.csv"))->required();
  Input(label->add_option("--landmarks", l->landmarks, "landmarks.json"))->required();
  Output(label->add_option("--out", l->out, "labels.csv to write"), {".check.json"})->required();
  Output(label->add_option("--yolo", l->yolo, "Also export YOLO labels into this folder"));
  Output(label->add_option("--coco", l->coco, "Also export COCO annotations to this JSON file"));
  label->add_flag("--odometry-fill,!--no-odometry-fill", l->odometry_fill,
                  "Also label the frames around each labelled stretch where the anchor is too small to detect: "
                  "the landmark's rectangle fitted to its labels, projected through odometry, placed by template "
                  "match (source 'odometry'; on by default where frames.csv has odometry)");
  label->add_option("--fill-max-frames", l->fill.max_frames, "Odometry fill: frames beyond a label")
      ->capture_default_str();
  label->add_option("--fill-min-ncc", l->fill.min_ncc, "Odometry fill: template match score a label needs (0-1)")
      ->capture_default_str();
  label->add_option("--fill-max-misses", l->fill.max_misses, "Odometry fill: failed matches in a row that end a walk")
      ->capture_default_str();
  label->add_option("--threads", l->fill.threads, "Worker threads (0 = all)")->capture_default_str();
  SetCallback(label, [l]() { RunLabel(*l); });
}

}  // namespace slowmark::cli
