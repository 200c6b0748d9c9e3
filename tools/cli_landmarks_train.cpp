// slowmark landmarks train: the landmark detector (HOG + linear SVM per landmark, hard negative
// mining, calibrated threshold; landmarks/detector.h) from labels.csv, with the anchors' boards
// hidden (landmarks/anchor_boards.h) and one verdict per landmark.
#include <iostream>
#include <memory>

#include "anchors/anchors_csv.h"
#include "core/error.h"
#include "core/recording.h"
#include "landmarks/detector.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct TrainArgs {
  std::string recording, labels, landmarks, anchors, out;
  DetectorOptions options;
  bool force = false;
};

// anchors.csv rows (in file order, from line 2) must name frames of the recording: a file of
// another run would hide boards in the wrong places.
void CheckAnchorFrames(const std::vector<AnchorRow>& rows, const std::string& file, const Recording& recording) {
  std::vector<long> frames;
  for (const AnchorRow& r : rows) frames.push_back(r.frame);
  CheckFramesInRecording(frames, file, recording);
}

void RunTrain(const TrainArgs& a) {
  a.options.Check();
  const Recording recording = ReadRecording(a.recording);
  const std::vector<LabelRow> labels = ReadLabels(a.labels);
  if (labels.empty()) throw Error(a.labels + ": the label set is empty (no labels to learn from)");
  CheckLabelFrames(labels, a.labels, recording);
  const std::vector<LandmarkSpec> specs = a.landmarks.empty() ? std::vector<LandmarkSpec>{} : ReadLandmarks(a.landmarks);
  const std::vector<AnchorRow> anchors = a.anchors.empty() ? std::vector<AnchorRow>{} : ReadAnchors(a.anchors);
  CheckAnchorFrames(anchors, a.anchors, recording);
  if (a.options.anchor_boards.hide && specs.empty() && anchors.empty())
    throw UsageError("landmarks train: the anchors' boards are hidden by default (test runs lack them), but without "
                     "--anchors anchors.csv or --landmarks landmarks.json they cannot be placed; give them, or "
                     "--keep-anchors to train on the frames as recorded (the detector then also learns the boards)");
  TrainReport report;
  const LandmarkDetector detector = TrainDetector(recording, labels, specs, a.options, &report, anchors);
  detector.Save(a.out, a.force);
  std::cout << report.BriefReport(detector);
  Wrote() << "wrote " << a.out << " (" << report.seconds << " s)\n";
}

// The detector's training options on `app`, one flag each, by part of DetectorOptions
// (landmarks/detector_options.h; the fields not here keep their defaults).
void AddPyramidOptions(CLI::App* app, PyramidOptions* o) {
  app->add_option("--cell", o->cell, "HOG cell, px")->capture_default_str();
  app->add_option("--max-scale-factor", o->max_scale_factor,
                  "Search boxes up to this x the largest labelled box (closer views than the labels')")
      ->capture_default_str();
  app->add_option("--stretch", o->stretch,
                  "Horizontal stretches, first 1 (oblique views; those above --max-search-stretch shape training only)")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--max-search-stretch", o->max_search_stretch,
                  "Stretches above this shape training only and are not searched (speed)")
      ->capture_default_str();
  app->add_option("--stretch-every", o->stretch_scale_every,
                  "Stretches > 1 only at every n-th pyramid scale (larger: faster, coarser in scale)")
      ->capture_default_str();
  app->add_flag("!--no-colour", o->colour, "HOG only, no colour values per cell");
  app->add_flag("!--absolute-brightness", o->relative_brightness,
                "The colour values' brightness absolute (S / 768) instead of relative to the cell's row neighbours: "
                "it then follows the level of the light");
}

void AddTemplateOptions(CLI::App* app, TemplateOptions* o) {
  app->add_option("--template-cells", o->min_cells, "Least template area, cells")->capture_default_str();
  app->add_option("--max-template-cells", o->max_cells,
                  "Largest template area, cells (each landmark gets as many cells of --template-cell-px px as the "
                  "lower quartile of its labels covers, within these two; equal to --template-cells: that for all)")
      ->capture_default_str();
  app->add_option("--template-cell-px", o->cell_px, "Side of a template cell at the lower quartile of the labels, px")
      ->capture_default_str();
}

void AddContextOptions(CLI::App* app, ContextOptions* o) {
  app->add_option("--contexts", o->factors,
                  "Candidate contexts: the template covers each label grown by one of these; each landmark keeps the "
                  "one with the best far validation score")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--context-widths", o->widths,
                  "The width's context for each of --contexts (default: the same as the height's)")
      ->delimiter(',');
  app->add_option("--context-above-camera", o->above_camera,
                  "> 0: the context of a landmark wholly above the camera's height, seen against its own wall "
                  "or roof, instead of --contexts (0: off)")
      ->capture_default_str();
}

void AddRefinementOptions(CLI::App* app, RefinementOptions* o) {
  app->add_option("--refine-steps", o->steps,
                  "Box refinement around each best window: fractional scale and stretch steps each side (0: off)")
      ->capture_default_str();
  app->add_flag("!--no-refine-subcell", o->subcell,
                "Keep the refinement's grid box instead of moving it to the peak of a parabola through the "
                "neighbouring windows' scores");
}

void AddPositiveOptions(CLI::App* app, PositiveOptions* o) {
  app->add_option("--max-positive-frames", o->max_frames, "Labelled frames used per landmark (evenly subsampled)")
      ->capture_default_str();
  app->add_option("--augment-scales", o->augment_scales, "Extra positives from the frames scaled down by these (far views)")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--occluded-positives", o->occluded,
                  "Extra positives per training frame of a landmark reaching below the camera's height, with part of "
                  "it hidden behind a patch of the scene (a trunk in front, furniture below); 0: none")
      ->capture_default_str();
}

void AddMiningOptions(CLI::App* app, MiningOptions* o) {
  app->add_option("--hard-rounds", o->hard_rounds, "Hard negative mining rounds")->capture_default_str();
  app->add_option("--mining-frames", o->frames, "Training frames scanned per mining round")->capture_default_str();
  app->add_option("--hard-per-frame", o->hard_per_frame, "Hard negatives added per scanned frame and round")
      ->capture_default_str();
  app->add_option("--negative-iou", o->negative_iou, "Windows below this IoU with the label are negatives (random and mined)")
      ->capture_default_str();
}

void AddCalibrationOptions(CLI::App* app, CalibrationOptions* o) {
  app->add_option("--quantile", o->threshold_quantile,
                  "Threshold = this quantile of the validation frames' best false-window score")
      ->capture_default_str();
  app->add_option("--calibration-frames", o->frames,
                  "Held-out labelled frames the threshold is calibrated on (0: the validation frames alone)")
      ->capture_default_str();
}

void AddDetectorOptions(CLI::App* app, DetectorOptions* o) {
  app->add_flag("!--keep-anchors", o->anchor_boards.hide,
                "Train on the frames as recorded (default: the anchors' boards are hidden, as test runs lack them)");
  AddMiningOptions(app, &o->mining);
  AddPyramidOptions(app, &o->pyramid);
  AddTemplateOptions(app, &o->template_size);
  app->add_option("--svm-c", o->svm.c, "SVM C")->capture_default_str();
  AddCalibrationOptions(app, &o->calibration);
  AddPositiveOptions(app, &o->positives);
  AddContextOptions(app, &o->context);
  AddRefinementOptions(app, &o->refinement);
  app->add_option("--seed", o->random_seed, "Random seed (negative sampling)")->capture_default_str();
  app->add_option("--threads", o->threads, "Worker threads (0 = all)")->capture_default_str();
}

}  // namespace

void AddLandmarksTrainCommand(CLI::App* group) {
  auto t = std::make_shared<TrainArgs>();
  CLI::App* train = group->add_subcommand(
      "train", "Train the landmark detector (HOG + linear SVM per landmark, hard negative mining,\n"
               "calibrated threshold) from labels.csv. Writes a model folder (model.json + weights.bin).");
  Input(train->add_option("--recording", t->recording, "Recording folder the labels belong to"))->required();
  Input(train->add_option("--labels", t->labels, "labels.csv"))->required();
  Input(train->add_option("--landmarks", t->landmarks,
                    "landmarks.json (names; and where each label's anchor board is, to hide it)"));
  Input(train->add_option("--anchors", t->anchors, "anchors.csv (the tags' exact corners, to hide their boards)"));
  Output(train->add_option("--out", t->out, "Detector folder to write"))->required();
  AddDetectorOptions(train, &t->options);
  train->add_flag("--force", t->force, "Replace the detector folder if it exists");
  SetCallback(train, [t]() { RunTrain(*t); });
}

}  // namespace slowmark::cli
