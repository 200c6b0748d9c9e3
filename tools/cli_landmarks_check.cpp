// `slowmark landmarks check`: the whole verdict on each landmark (issue 22) — the region
// checks of `define`, the label checks of `label` (with --labels), the detector's held-out
// recall and precision (with --detector) — and a contact sheet of each landmark's labelled
// views, so that a user sees what the detector and the map will learn.
#include <cstdio>
#include <iostream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "anchors/anchors_csv.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_crop.h"
#include "landmarks/detector.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_check.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct CheckArgs {
  std::string recording, anchors, landmarks, labels, detector, out;
  int sheet_views = 24;
};

// Up to `count` of the landmark's labels, spread evenly over the run, cropped (seam-wrapped)
// and scaled to 96 px high in a grid of 8 per row, each with its frame id.
cv::Mat ContactSheet(const Recording& rec, const std::vector<LabelRow>& labels, int landmark, int count) {
  std::vector<const LabelRow*> own;
  for (const LabelRow& l : labels)
    if (l.landmark == landmark) own.push_back(&l);
  constexpr int kTile = 96, kPerRow = 8;
  const int n = std::min<int>(count, int(own.size()));
  const int rows = std::max(1, (n + kPerRow - 1) / kPerRow);
  cv::Mat sheet(rows * (kTile + 16), kPerRow * kTile, CV_8UC3, cv::Scalar(255, 255, 255));
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < rec.frames.size(); ++i) index_of[rec.frames[i].frame] = i;
  const bool panorama = rec.info.camera.type == CameraModelType::kPanorama;
  for (int k = 0; k < n; ++k) {
    const LabelRow& l = *own[size_t((long(k) * long(own.size())) / n)];
    const cv::Mat image = rec.LoadImage(index_of.at(l.frame));
    cv::Mat crop = CropWrapped(image, int(l.box.x), int(l.box.y), std::max(1, int(l.box.w)), std::max(1, int(l.box.h)),
                               panorama);
    const double scale = std::min(double(kTile) / crop.cols, double(kTile) / crop.rows);
    cv::resize(crop, crop, cv::Size(std::max(1, int(crop.cols * scale)), std::max(1, int(crop.rows * scale))), 0, 0,
               scale < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
    const int x = (k % kPerRow) * kTile, y = (k / kPerRow) * (kTile + 16);
    crop.copyTo(sheet(cv::Rect(x, y, crop.cols, crop.rows)));
    cv::putText(sheet, std::to_string(l.frame), {x + 2, y + kTile + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  return sheet;
}

void RunCheck(const CheckArgs& a) {
  const Recording rec = ReadRecording(a.recording);
  const std::vector<AnchorRow> anchors = ReadAnchors(a.anchors);
  const std::vector<LandmarkSpec> specs = ReadLandmarks(a.landmarks);
  if (specs.empty()) throw Error(a.landmarks + ": no landmarks defined");
  std::vector<LabelRow> labels = a.labels.empty() ? GenerateLabels(rec, anchors, specs) : ReadLabels(a.labels);
  if (!a.labels.empty()) CheckLabelFrames(labels, a.labels, rec);
  std::map<int, const LandmarkModel*> models;
  std::optional<LandmarkDetector> detector;
  if (!a.detector.empty()) {
    detector = LandmarkDetector::Load(a.detector);
    for (const LandmarkModel& m : detector->models()) models[m.id] = &m;
  }
  AtomicDirectory dir(a.out, true);
  nlohmann::json all = nlohmann::json::array();
  for (const LandmarkSpec& s : specs) {
    std::vector<Verdict> steps;
    const LandmarkCheck region = CheckLandmarkRegion(rec, anchors, s);
    std::cout << region.verdict.Line("define", s.id, s.name) << "\n";
    steps.push_back(region.verdict);
    nlohmann::json j = {{"landmark", s.id}, {"name", s.name}, {"define", region.ToJson()}};
    const LabelCheck label = CheckLabels(rec, labels, s.id);
    std::cout << label.verdict.Line("label", s.id, s.name) << "\n";
    steps.push_back(label.verdict);
    j["label"] = label.ToJson();
    if (detector) {
      const auto it = models.find(s.id);
      const Verdict v = it == models.end()
                            ? Verdict::Unusable("the detector has no model for it", "train the detector with this landmarks.json")
                            : TrainVerdict(it->second->validation_frames, it->second->validation_recall,
                                           it->second->validation_precision);
      std::cout << v.Line("train", s.id, s.name) << "\n";
      steps.push_back(v);
      j["train"] = v.ToJson();
    }
    const Verdict whole = Verdict::Worst(steps);
    j.update(whole.ToJson());
    const std::string sheet = "landmark_" + std::to_string(s.id) + "_views.png";
    WriteImageAtomic(dir.path() / sheet, ContactSheet(rec, labels, s.id, a.sheet_views));
    j["sheet"] = sheet;
    std::cout << "landmark " << s.id << " (" << s.name << "): " << whole.LevelName() << "; views in " << a.out << "/"
              << sheet << "\n";
    all.push_back(j);
  }
  WriteFileAtomic(dir.path() / "check.json", nlohmann::json{{"landmarks", all}}.dump(2) + "\n");
  dir.Commit();
  Wrote() << "wrote " << a.out << "/check.json\n";
}

}  // namespace

void AddLandmarksCheckCommand(CLI::App* group) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* c = group->add_subcommand(
      "check", "The verdict on each landmark: its region (distinctiveness, frames in the image, parallax), its\n"
               "labels (count, area labelled from) and, with --detector, its held-out recall and precision;\n"
               "with a contact sheet of its labelled views. Writes <out>/check.json and one PNG per landmark.");
  Input(c->add_option("--recording", a->recording, "Mapping recording (with the anchors)"))->required();
  Input(c->add_option("--anchors", a->anchors, "anchors.csv"))->required();
  Input(c->add_option("--landmarks", a->landmarks, "landmarks.json"))->required();
  Input(c->add_option("--labels", a->labels, "labels.csv (default: labelled from the anchors now)"));
  Input(c->add_option("--detector", a->detector, "Detector folder (adds the detector's verdict)"));
  c->add_option("--sheet-views", a->sheet_views, "Views per contact sheet")->capture_default_str()->check(CLI::Range(1, 200));
  Output(c->add_option("--out", a->out, "Folder to write (replaced)"))->required();
  SetCallback(c, [a]() { RunCheck(*a); });
}

}  // namespace slowmark::cli
