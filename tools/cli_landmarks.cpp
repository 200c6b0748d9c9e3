// slowmark landmarks define|label|train|detect|views: the minimal-supervision pipeline of
// ICIAP 2022 §3.1 and §3.3 (landmarks/*.h). docs/landmarks.md describes the files.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "anchors/anchors_csv.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/recording.h"
#include "landmarks/define.h"
#include "landmarks/detection_sheet.h"
#include "landmarks/detections.h"
#include "landmarks/detector.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_check.h"
#include "landmarks/odometry_fill.h"
#include "landmarks/views.h"
#include "tools/cli_common.h"
#include "tools/landmark_pick.h"

namespace slowmark::cli {
namespace {

Box ParseBox(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    try {
      size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError("--box: '" + text + "' is not x,y,w,h (pixels)");
    }
  }
  if (v.size() != 4) throw UsageError("--box: '" + text + "' is not x,y,w,h (pixels)");
  return {v[0], v[1], v[2], v[3]};
}

// ---------------------------------------------------------------------------------------
struct DefineArgs {
  std::string recording, anchors, out, offset, name;
  std::vector<std::string> boxes;
  int anchor = -1, id = -1, random = 0;
  std::vector<long> frames;
  double size = 1.0;
  std::uint64_t seed = 1;
  bool auto_mode = false, append = false, box_units = false, force = false, pick = false;
};

void RunDefine(const DefineArgs& a) {
  const int modes =
      int(!a.boxes.empty()) + int(!a.offset.empty()) + int(a.random > 0) + int(a.auto_mode) + int(a.pick);
  if (modes != 1)
    throw UsageError("landmarks define: give exactly one of --box (with --frame), --pick, --offset, --random, --auto");
  if (a.boxes.size() != a.frames.size())
    throw UsageError("landmarks define: " + std::to_string(a.boxes.size()) + " --box but " +
                     std::to_string(a.frames.size()) + " --frame: give one --frame F per --box, in the same order");
  const Recording recording = ReadRecording(a.recording);
  const std::vector<AnchorRow> anchors = ReadAnchors(a.anchors);
  DefineContext c{&recording, &anchors, a.anchor, a.id, a.name, !a.box_units};
  std::vector<LandmarkSpec> added;
  std::string note;
  std::vector<long> frames = a.frames;
  std::vector<Box> boxes;
  for (const std::string& b : a.boxes) boxes.push_back(ParseBox(b));
  if (a.pick) {  // the box dragged in the frame where the tag is seen largest: as --frame F --box B
    const long frame = LargestAnchorFrame(anchors, a.anchor);
    Box anchor_box;
    for (const AnchorRow& r : anchors)
      if (r.id == a.anchor && r.frame == frame) anchor_box = r.box;
    const std::string fallback = "slowmark landmarks define --recording " + a.recording + " --anchors " + a.anchors +
                                 " --anchor " + std::to_string(a.anchor) + " --frame " + std::to_string(frame) +
                                 " --box X,Y,W,H --out " + a.out + (a.append ? " --append" : "");
    boxes.push_back(PickBox(recording, frame, anchor_box, fallback));
    frames.push_back(frame);
    std::cout << "picked frame " << frame << " box " << FormatFixed(boxes.back().x, 1) << ","
              << FormatFixed(boxes.back().y, 1) << "," << FormatFixed(boxes.back().w, 1) << ","
              << FormatFixed(boxes.back().h, 1) << "\n";
  }
  if (!boxes.empty()) {
    std::vector<DrawnBox> drawn;
    for (size_t i = 0; i < boxes.size(); ++i) {
      drawn.push_back({frames[i], boxes[i]});
      const Box& b = drawn.back().box;
      if (b.y < 1 || b.y + b.h > recording.info.camera.height - 1)
        std::cerr << "warning: the box in frame " << frames[i] << " touches the image's top or bottom edge: if the "
                  << "image cuts the landmark there, its offset and size come out wrong; draw it where it is in full view\n";
    }
    added.push_back(DefineFromBoxes(c, drawn));
    if (drawn.size() > 1) {
      const LandmarkSpec& s = added.back();
      note = " (medians of " + std::to_string(drawn.size()) + " boxes)";
      const double offset_spread = s.defined["offset_spread"], size_spread = s.defined["size_spread"];
      if (offset_spread > 0.5 || size_spread > 1.3)
        std::cerr << "warning: the boxes disagree (a centre " << offset_spread << " anchor boxes from the median, a size "
                  << size_spread << "x off it): check that each box is drawn on the same region\n";
    }
  } else if (!a.offset.empty()) {
    added.push_back(DefineFromOffset(c, a.offset, a.size));
  } else if (a.random > 0) {
    RandomRegionOptions o;
    o.count = a.random;
    o.random_seed = a.seed;
    added = DefineRandom(c, o);
  } else {
    const AutoChoice choice = DefineAuto(c, AutoRegionOptions());
    added.push_back(choice.spec);
    note = " (distinctiveness " + std::to_string(choice.score) + " best of " + std::to_string(choice.candidates) +
           " candidates)";
  }
  std::vector<LandmarkSpec> existing;
  if (a.append && std::filesystem::exists(a.out)) existing = ReadLandmarks(a.out);
  std::vector<LandmarkSpec> all = AppendSpecs(existing, added);
  // The region's verdict (landmarks/landmark_check.h), stored with the spec; an unusable
  // region is refused unless --force (random regions, the scaling experiment's, are kept).
  std::vector<std::string> refused;
  for (size_t k = existing.size(); k < all.size(); ++k) {
    LandmarkSpec& s = all[k];
    const LandmarkCheck check = CheckLandmarkRegion(recording, anchors, s);
    s.defined["check"] = check.ToJson();
    std::cout << check.verdict.Line("define", s.id, s.name) << "\n";
    if (check.verdict.level == Verdict::Level::kUnusable && a.random == 0 && !a.force) refused.push_back("'" + s.name + "'");
  }
  if (!refused.empty())
    throw Error("landmarks define: " + refused.front() + " is unusable as a landmark (above); nothing was written to " +
                a.out + " (--force writes it anyway)");
  WriteLandmarks(a.out, all);
  for (size_t k = existing.size(); k < all.size(); ++k) {
    const LandmarkSpec& s = all[k];
    std::cout << "landmark " << s.id << " '" << s.name << "': anchor " << s.anchor << ", offset " << s.offset_x << ", "
              << s.offset_y << ", size " << s.width << " x " << s.height
              << (s.geometry == "wall" ? " tag sides on the tag's wall (" : " anchor boxes (") << s.mode << ")" << note
              << "\n";
  }
  std::cout << "wrote " << a.out << ": " << all.size() << " landmarks\n";
}

// ---------------------------------------------------------------------------------------
struct LabelArgs {
  std::string recording, anchors, landmarks, out, yolo, coco;
  bool odometry_fill = true;
  OdometryFillOptions fill;
};

void PrintFillReport(const OdometryFillReport& r) {
  for (size_t k = 0; k < r.landmarks.size(); ++k)
    std::cout << "landmark " << r.landmarks[k] << ": " << r.filled[k] << " labels filled through odometry ("
              << r.clusters_fitted[k] << " of " << r.clusters[k] << " label clusters fitted, worst fit "
              << std::setprecision(2) << std::fixed << r.fit_error_px[k] << std::defaultfloat << " px RMS)\n";
}

void RunLabel(const LabelArgs& a) {
  const Recording recording = ReadRecording(a.recording);
  const std::vector<AnchorRow> anchors = ReadAnchors(a.anchors);
  const std::vector<LandmarkSpec> specs = ReadLandmarks(a.landmarks);
  if (specs.empty()) throw Error(a.landmarks + ": no landmarks defined");
  LabelReport report;
  std::vector<LabelRow> labels = GenerateLabels(recording, anchors, specs, &report);
  for (size_t k = 0; k < report.landmarks.size(); ++k)
    std::cout << "landmark " << report.landmarks[k] << ": " << report.labels[k] << " labels (anchor known in "
              << report.anchor_frames[k] << " frames, region outside the image in " << report.outside[k] << ")\n";
  if (a.odometry_fill && !recording.has_odometry)
    std::cout << "no odometry fill: the recording has no odometry (frames.csv odom_*)\n";
  if (a.odometry_fill && recording.has_odometry) {
    OdometryFillReport fill;
    labels = FillLabelsByOdometry(recording, labels, a.fill, &fill);
    PrintFillReport(fill);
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
  std::cout << "wrote " << a.out << ": " << labels.size() << " labels (verdicts in " << check_file.string() << ")\n";
  if (!a.yolo.empty()) {
    ExportYolo(recording, labels, specs, a.yolo);
    std::cout << "wrote YOLO labels to " << a.yolo << "\n";
  }
  if (!a.coco.empty()) {
    ExportCoco(recording, labels, specs, a.coco);
    std::cout << "wrote COCO annotations to " << a.coco << "\n";
  }
}

// ---------------------------------------------------------------------------------------
struct TrainArgs {
  std::string recording, labels, landmarks, anchors, out;
  DetectorOptions options;
  bool force = false;
};

// " (far scores: 1 0.41, 1.25 0.44, ...)" when several contexts were tried.
std::string ContextsTried(const TrainReport& report, int landmark) {
  const auto it = report.contexts_tried.find(landmark);
  if (it == report.contexts_tried.end() || it->second.size() < 2) return "";
  std::ostringstream out;
  out << " (far scores:" << std::setprecision(3);
  for (const TrainReport::ContextTried& c : it->second) {
    out << " " << c.height;
    if (c.width != c.height) out << "x" << c.width << "w";
    out << " " << c.far_score;
  }
  out << ")";
  return out.str();
}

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
  for (const LandmarkModel& m : detector.models())
    std::cout << "landmark " << m.id << ": template " << m.cells_w << "x" << m.cells_h << " cells, " << m.positives
              << " positives, " << m.negatives << " negatives, threshold " << m.threshold << "; validation ("
              << m.validation_frames << " frames): recall " << m.validation_recall << ", precision "
              << m.validation_precision << ", far recall " << m.far_recall << "; context " << m.context
              << (m.context_width != m.context ? " (width " + FormatNumber(m.context_width) + ")" : std::string())
              << ContextsTried(report, m.id) << "\n";
  for (const LandmarkModel& m : detector.models())
    std::cout << TrainVerdict(m.validation_frames, m.validation_recall, m.validation_precision).Line("train", m.id, m.name)
              << "\n";
  if (report.board_frames > 0) std::cout << "anchor boards hidden in " << report.board_frames << " frames\n";
  std::cout << "wrote " << a.out << " (" << report.seconds << " s)\n";
}

// ---------------------------------------------------------------------------------------
struct DetectArgs {
  std::string recording, detector, out, sheet;
  DetectRecordingOptions options;
  DetectionSheetOptions sheet_options;
};

void RunDetect(const DetectArgs& a) {
  a.sheet_options.Check();
  const Recording recording = ReadRecording(a.recording);
  const LandmarkDetector detector = LandmarkDetector::Load(a.detector);
  const std::vector<DetectionRow> rows = DetectRecording(recording, detector, a.options);
  WriteDetections(a.out, rows);
  std::cout << "wrote " << a.out << ": " << rows.size() << " detections over " << recording.frames.size() << " frames\n";
  if (a.sheet.empty()) return;
  const std::filesystem::path truth_csv = recording.dir / "truth.csv";
  const std::vector<TruthRow> truth = std::filesystem::exists(truth_csv) ? ReadTruth(truth_csv) : std::vector<TruthRow>{};
  WriteImageAtomic(a.sheet, DetectionSheet(recording, rows, truth, a.sheet_options));
  std::cout << "wrote " << a.sheet << " (" << a.sheet_options.frames << " frames; white: truth boxes)\n";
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
  std::cout << "wrote " << a.out << "\n";
}

}  // namespace

void AddLandmarksCommand(CLI::App& app) {
  CLI::App* group = app.add_subcommand(
      "landmarks",
      "Learn landmarks from anchors with minimal supervision (ICIAP 2022 §3.1, §3.3):\n"
      "define a landmark once, label it in every frame, train a detector, detect, extract views.");
  group->require_subcommand(1);

  auto d = std::make_shared<DefineArgs>();
  CLI::App* define = group->add_subcommand(
      "define",
      "Set a landmark relative to an anchor, once: (a) --frame F --box x,y,w,h; (c) --offset\n"
      "above|below|left|right [--size S]; --random N --seed S; (b) --auto (most distinctive region).");
  Input(define->add_option("--recording", d->recording, "Recording folder"))->required();
  Input(define->add_option("--anchors", d->anchors, "anchors.csv (slowmark anchors)"))->required();
  define->add_option("--anchor", d->anchor, "Anchor id")->required()->check(CLI::NonNegativeNumber);
  Output(define->add_option("--out", d->out, "landmarks.json to write"))->required();
  define->add_option("--frame", d->frames, "(a) frame id where --box is drawn (repeat with --box for several frames)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  define->add_option("--box", d->boxes,
                     "(a) landmark box in that frame: x,y,w,h pixels. Boxes drawn in several frames (--frame F1 --box B1\n"
                     "--frame F2 --box B2 ...) give the medians of their offsets and sizes: steadier labels than one view")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  define->add_option("--offset", d->offset, "(c) named fixed offset")->check(CLI::IsMember({"above", "below", "left", "right"}));
  define->add_option("--size", d->size, "(c) region side, anchor-box units")->capture_default_str();
  define->add_option("--random", d->random, "N random regions around the anchor")->check(CLI::PositiveNumber);
  define->add_option("--seed", d->seed, "Random seed for --random")->capture_default_str();
  define->add_flag("--auto", d->auto_mode, "(b) the most distinctive region around the anchor");
  define->add_flag("--pick", d->pick,
                   "(a) drag the landmark's box in a window showing the frame where the tag is seen largest "
                   "(needs a display; writes what --frame F --box x,y,w,h writes)");
  define->add_option("--id", d->id, "Landmark id (default: the next free one)");
  define->add_option("--name", d->name, "Landmark name");
  define->add_flag("--append", d->append, "Add to an existing landmarks.json");
  define->add_flag("--force", d->force,
                   "Replace an existing --out, and write a region even when its check (distinctiveness, share of "
                   "frames in the image, parallax) finds it unusable");
  define->add_flag("--box-units", d->box_units,
                   "(a) measure the drawn boxes in anchor-box units (the paper's fixed 2D offset) even where the\n"
                   "tag's corners are known (default: on the tag's wall, which stays right in close oblique views)");
  SetCallback(define, [d]() { RunDefine(*d); });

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

  auto t = std::make_shared<TrainArgs>();
  CLI::App* train = group->add_subcommand(
      "train", "Train the landmark detector (HOG + linear SVM per landmark, hard negative mining,\n"
               "calibrated threshold) from labels.csv. Writes a model folder (model.json + weights.bin).");
  Input(train->add_option("--recording", t->recording, "Recording folder the labels belong to"))->required();
  Input(train->add_option("--labels", t->labels, "labels.csv"))->required();
  Input(train->add_option("--landmarks", t->landmarks,
                    "landmarks.json (names; and where each label's anchor board is, to hide it)"));
  Input(train->add_option("--anchors", t->anchors, "anchors.csv (the tags' exact corners, to hide their boards)"));
  train->add_flag("!--keep-anchors", t->options.anchor_boards.hide,
                  "Train on the frames as recorded (default: the anchors' boards are hidden, as test runs lack them)");
  Output(train->add_option("--out", t->out, "Detector folder to write"))->required();
  train->add_option("--hard-rounds", t->options.hard_rounds, "Hard negative mining rounds")->capture_default_str();
  train->add_option("--mining-frames", t->options.mining_frames, "Training frames scanned per mining round")
      ->capture_default_str();
  train->add_option("--hard-per-frame", t->options.hard_per_frame, "Hard negatives added per scanned frame and round")
      ->capture_default_str();
  train->add_option("--cell", t->options.cell, "HOG cell, px")->capture_default_str();
  train->add_option("--template-cells", t->options.template_cells, "Least template area, cells")->capture_default_str();
  train->add_option("--max-template-cells", t->options.max_template_cells,
                    "Largest template area, cells (each landmark gets as many cells of --template-cell-px px as the "
                    "lower quartile of its labels covers, within these two; equal to --template-cells: that for all)")
      ->capture_default_str();
  train->add_option("--template-cell-px", t->options.template_cell_px,
                    "Side of a template cell at the lower quartile of the labels, px")
      ->capture_default_str();
  train->add_option("--svm-c", t->options.svm.c, "SVM C")->capture_default_str();
  train->add_option("--quantile", t->options.threshold_quantile,
                    "Threshold = this quantile of the validation frames' best false-window score")
      ->capture_default_str();
  train->add_option("--max-positive-frames", t->options.max_positive_frames,
                    "Labelled frames used per landmark (evenly subsampled)")
      ->capture_default_str();
  train->add_option("--calibration-frames", t->options.calibration_frames,
                    "Held-out labelled frames the threshold is calibrated on (0: the validation frames alone)")
      ->capture_default_str();
  train->add_option("--max-scale-factor", t->options.max_scale_factor,
                    "Search boxes up to this x the largest labelled box (closer views than the labels')")
      ->capture_default_str();
  train->add_option("--augment-scales", t->options.augment_scales,
                    "Extra positives from the frames scaled down by these (far views)")
      ->delimiter(',')
      ->capture_default_str();
  train->add_option("--occluded-positives", t->options.occluded_positives,
                    "Extra positives per training frame of a landmark reaching below the camera's height, with part of "
                    "it hidden behind a patch of the scene (a trunk in front, furniture below); 0: none")
      ->capture_default_str();
  train->add_option("--contexts", t->options.contexts,
                    "Candidate contexts: the template covers each label grown by one of these; each landmark keeps the "
                    "one with the best far validation score")
      ->delimiter(',')
      ->capture_default_str();
  train->add_option("--context-widths", t->options.context_widths,
                    "The width's context for each of --contexts (default: the same as the height's)")
      ->delimiter(',');
  train->add_option("--context-above-camera", t->options.context_above_camera,
                    "> 0: the context of a landmark wholly above the camera's height, seen against its own wall "
                    "or roof, instead of --contexts (1.5 helps sim18's window, not the demo garden's; 0: off)")
      ->capture_default_str();
  train->add_option("--refine-steps", t->options.refine_steps,
                    "Box refinement around each best window: fractional scale and stretch steps each side (0: off)")
      ->capture_default_str();
  train->add_flag("!--no-refine-subcell", t->options.refine_subcell,
                  "Keep the refinement's grid box instead of moving it to the peak of a parabola through the "
                  "neighbouring windows' scores");
  train->add_option("--seed", t->options.random_seed, "Random seed (negative sampling)")->capture_default_str();
  train->add_option("--stretch", t->options.stretch,
                    "Horizontal stretches, first 1 (oblique views; those above --max-search-stretch shape training only)")
      ->delimiter(',')
      ->capture_default_str();
  train->add_option("--negative-iou", t->options.negative_iou,
                    "Windows below this IoU with the label are negatives (random and mined)")
      ->capture_default_str();
  train->add_option("--max-search-stretch", t->options.max_search_stretch,
                    "Stretches above this shape training only and are not searched (speed)")
      ->capture_default_str();
  train->add_option("--stretch-every", t->options.stretch_scale_every,
                    "Stretches > 1 only at every n-th pyramid scale (larger: faster, coarser in scale)")
      ->capture_default_str();
  train->add_flag("!--no-colour", t->options.colour, "HOG only, no colour values per cell");
  train->add_option("--threads", t->options.threads, "Worker threads (0 = all)")->capture_default_str();
  train->add_flag("--force", t->force, "Replace the detector folder if it exists");
  SetCallback(train, [t]() { RunTrain(*t); });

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
  AddLandmarksCheckCommand(group);
}

}  // namespace slowmark::cli
