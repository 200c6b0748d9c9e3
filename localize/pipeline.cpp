#include "localize/pipeline.h"

#include <chrono>
#include <fstream>
#include <map>
#include <optional>
#include <opencv2/core/utility.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/lawn.h"
#include "core/options.h"
#include "core/progress.h"
#include "landmarks/detections.h"
#include "landmarks/landmark_spec.h"
#include "localize/binary/binary_prior.h"
#include "localize/fusion.h"
#include "localize/landmark_geometry.h"

namespace slowmark {

void MapOptions::Check() const {
  CheckOption(method == "landmark-sfa" || method == "fourier-sfa", "MapOptions", "method",
              "must be landmark-sfa or fourier-sfa", method);
  split.Check();
  fourier.Check();
  landmark.Check();
  CheckOption(batch >= 1 && batch <= 100000, "MapOptions", "batch", "must be 1..100000", batch);
  CheckOption(max_weak_ratio > 0, "MapOptions", "max_weak_ratio", "must be > 0", max_weak_ratio);
  coverage.Check();
}

std::string MapReport::BriefReport(const std::string& out) const {
  char line[512];
  std::snprintf(line, sizeof line, "wrote %s (%s) in %.1f s, peak memory %ld MiB\n", out.c_str(), manifest.method.c_str(),
                seconds, peak_rss_mb);
  std::string s = line;
  for (const EstimatorEntry& e : manifest.estimators) {
    std::snprintf(line, sizeof line,
                  "  %-14s validation median %.2f m, mean %.2f m (%ld held-out, %ld training samples), weight %.2f\n",
                  e.name.c_str(), e.report.validation_median, e.report.validation_mean, e.report.validation_samples,
                  e.report.train_samples, e.weight);
    s += line;
  }
  for (const std::string& v : verdicts) s += v + "\n";
  return s + coverage.BriefReport("the mapping run");
}

long PeakRssMb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6)) / 1024;
  return 0;
}

void ForEachImageBatch(const Recording& rec, int batch,
                       const std::function<void(size_t, const std::vector<cv::Mat>&)>& f, const std::string& label) {
  Progress progress(label, long(rec.frames.size()), DefaultProgressOptions());
  for (size_t first = 0; first < rec.frames.size(); first += size_t(batch)) {
    const size_t n = std::min(size_t(batch), rec.frames.size() - first);
    std::vector<cv::Mat> images(n);
    cv::parallel_for_(cv::Range(0, int(n)), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) images[size_t(i)] = rec.LoadImage(first + size_t(i));
    });
    f(first, images);
    progress.Advance(long(n));
  }
  progress.Finish();
}

RowMatrix RecordingFourierFeatures(const Recording& rec, const sfa::FourierOptions& options, int batch) {
  RowMatrix out;
  ForEachImageBatch(rec, batch, [&](size_t first, const std::vector<cv::Mat>& images) {
    const RowMatrix f = sfa::FourierFeatureMatrix(images, options);
    if (out.rows() == 0) out.resize(long(rec.frames.size()), f.cols());
    out.middleRows(long(first), f.rows()) = f;
  }, "fourier features");
  return out;
}

namespace {
void RequireTruth(const Recording& rec) {
  for (const FrameRecord& f : rec.frames)
    if (!f.truth)
      throw Error((rec.dir / "frames.csv").string() + ": frame " + std::to_string(f.frame) +
                  ": field 'x': empty, but mapping needs the truth pose of every frame (x, y)");
}

std::vector<Eigen::Vector2d> TruthPositions(const Recording& rec) {
  std::vector<Eigen::Vector2d> out;
  for (const FrameRecord& f : rec.frames)
    if (f.truth) out.emplace_back(f.truth->x, f.truth->y);
  return out;
}

// The mapping run's coverage: computed, printed to stderr (before any long work, so that a
// user learns at once that the run is too short) and written as coverage.png into `dir`.
CoverageReport TotalCoverage(const Recording& rec, const Lawn& lawn, const CoverageOptions& o,
                             const std::filesystem::path& dir) {
  const std::vector<Eigen::Vector2d> positions = TruthPositions(rec);
  CoverageReport r = ComputeCoverage(lawn, positions, o);
  std::fputs(r.BriefReport("the mapping run").c_str(), stderr);
  WriteCoveragePng(dir / "coverage.png", lawn, positions, r, "mapping run " + rec.dir.filename().string());
  return r;
}

RowMatrix Targets(const Recording& rec) {
  RowMatrix t(long(rec.frames.size()), 2);
  for (size_t i = 0; i < rec.frames.size(); ++i) t.row(long(i)) << rec.frames[i].truth->x, rec.frames[i].truth->y;
  return t;
}
}  // namespace

MapReport MapFourierSfa(const Recording& mapping, const MapOptions& options, const std::filesystem::path& out) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  RequireTruth(mapping);
  const Lawn lawn = ReadLawn(mapping);
  AtomicDirectory dir(out, options.overwrite);
  MapReport report;
  report.coverage = TotalCoverage(mapping, lawn, options.coverage, dir.path());
  report.manifest.coverage = {{"total", report.coverage.ToJson()}};
  std::vector<long> frames;
  for (const FrameRecord& f : mapping.frames) frames.push_back(f.frame);
  const std::vector<bool> mask = ValidationMask(frames.size(), options.split);
  const RowMatrix fourier = RecordingFourierFeatures(mapping, options.fourier.fourier, options.batch);
  EstimatorEntry entry;
  entry.name = "fourier-sfa";
  entry.folder = "fourier-sfa";
  const FourierSfaEstimator est = TrainFourierSfa(fourier, frames, Targets(mapping), mask, options.fourier, &entry.report);
  entry.weight = WeightFromValidationError(entry.report.validation_median);
  est.Save(dir.path() / entry.folder);
  report.manifest.method = "fourier-sfa";
  report.manifest.camera = mapping.info.camera;
  report.manifest.options = {{"split", {{"blocks", options.split.blocks}, {"validation_every", options.split.validation_every}}}};
  report.manifest.estimators.push_back(entry);
  WriteManifest(dir.path(), report.manifest);
  dir.Commit();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.peak_rss_mb = PeakRssMb();
  return report;
}

namespace {
}  // namespace

RowMatrix TruthPositionsOf(const Recording& rec, const std::vector<long>& frames) {
  std::map<long, const FrameRecord*> by_frame;
  for (const FrameRecord& f : rec.frames) by_frame[f.frame] = &f;
  RowMatrix t(long(frames.size()), 2);
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = *by_frame.at(frames[i]);
    if (!f.truth)
      throw Error((rec.dir / "frames.csv").string() + ": frame " + std::to_string(f.frame) +
                  ": field 'x': empty, but the truth pose of every frame used is needed (x, y)");
    t.row(long(i)) << f.truth->x, f.truth->y;
  }
  return t;
}

CoverageReport MapCoverageOnly(const Recording& mapping, const MapOptions& options, const std::filesystem::path& out) {
  options.Check();
  RequireTruth(mapping);
  const Lawn lawn = ReadLawn(mapping);
  AtomicDirectory dir(out, options.overwrite);
  const CoverageReport r = TotalCoverage(mapping, lawn, options.coverage, dir.path());
  WriteFileAtomic(dir.path() / "coverage.json", r.ToJson().dump(2) + "\n");
  dir.Commit();
  return r;
}

namespace {

// A landmark's own coverage: the positions its mapping views came from.
nlohmann::json LandmarkCoverage(int id, const RowMatrix& targets, const Lawn& lawn, const CoverageOptions& o) {
  std::vector<Eigen::Vector2d> positions;
  for (long i = 0; i < targets.rows(); ++i) positions.emplace_back(targets(i, 0), targets(i, 1));
  nlohmann::json j = ComputeCoverage(lawn, positions, o).ToJson();
  j["landmark"] = id;
  return j;
}

// map's verdict: the validation median against the constant guess's (the garden's size as the
// held-out views see it).
Verdict MapVerdict(const EstimatorReport& r, const MapOptions& o) {
  char reason[256];
  const double ratio = r.constant_validation_median > 0 ? r.validation_median / r.constant_validation_median : 0;
  std::snprintf(reason, sizeof reason, "validation median %.2f m, %.2f of the %.2f m of always answering the mean position",
                r.validation_median, ratio, r.constant_validation_median);
  if (ratio <= o.max_weak_ratio) return Verdict::Ok(reason);
  return Verdict::Weak(std::string(reason) + " (above " + FormatNumber(o.max_weak_ratio) + ": it cannot help the fusion)",
                       "define a region that is one distinctive object (landmarks define --auto, or a box around a "
                       "whole window, door or gate), or drive the mapping run where it is seen; --keep-weak keeps it");
}

}  // namespace

namespace {

// The detector, checked against the mapping recording's camera and the landmarks defined.
LandmarkDetector LoadDetectorFor(const Recording& mapping, const std::vector<LandmarkSpec>& specs,
                                 const std::filesystem::path& detector_dir) {
  LandmarkDetector detector = LandmarkDetector::Load(detector_dir);
  const CameraModel& cam = detector.camera();
  if (cam.type != mapping.info.camera.type || cam.width != mapping.info.camera.width || cam.height != mapping.info.camera.height)
    throw Error((detector_dir / "model.json").string() + ": field 'camera': the detector was trained on " +
                std::to_string(cam.width) + "x" + std::to_string(cam.height) + " images, the recording has " +
                std::to_string(mapping.info.camera.width) + "x" + std::to_string(mapping.info.camera.height));
  for (const LandmarkSpec& s : specs) detector.model(s.id);  // every defined landmark has a detector model
  return detector;
}

// The mapping run's views of every landmark, with its anchor boards hidden, as the detector was
// trained: the test runs have none. Each detection places its landmark's board through the spec.
// The detections are also returned in *detections.
std::vector<ViewStream> MappingViewStreams(const Recording& mapping, const LandmarkDetector& detector,
                                           const std::vector<LandmarkSpec>& specs, const ViewOptions& vo,
                                           std::vector<DetectionRow>* detections_out) {
  std::vector<DetectionRow>& detections = *detections_out;
  detections = DetectRecording(mapping, detector, DetectRecordingOptions());
  std::vector<LabelRow> placed;
  for (const DetectionRow& d : detections) placed.push_back({d.frame, d.landmark, d.box, AnchorSource::kDetector});
  const AnchorBoardOptions& bo = detector.options().anchor_boards;
  const AnchorBoards boards = bo.hide ? AnchorBoards(mapping, placed, specs, {}, bo) : AnchorBoards();
  return ExtractViewStreams(mapping, detections, detector, vo, &boards);
}

// What mapping one landmark gave: its estimator's entry when kept, else the reason it was dropped.
struct LandmarkOutcome {
  std::optional<EstimatorEntry> kept;
  nlohmann::json dropped;
};

// The landmark's geometry (localize/landmark_geometry.h) from its detections in the mapping run
// and the truth poses, printed; nullopt (with a note) when the views do not determine it.
std::optional<LandmarkGeometry> MappingGeometry(const Recording& mapping, const LandmarkSpec& spec,
                                                const std::vector<DetectionRow>& detections) {
  std::map<long, const FrameRecord*> by_frame;
  for (const FrameRecord& f : mapping.frames) by_frame[f.frame] = &f;
  std::vector<Pose2> poses;
  std::vector<Box> boxes;
  for (const DetectionRow& d : detections) {
    if (d.landmark != spec.id) continue;
    const auto it = by_frame.find(d.frame);
    if (it == by_frame.end() || !it->second->truth) continue;
    poses.push_back(*it->second->truth);
    boxes.push_back(d.box);
  }
  const std::optional<LandmarkGeometry> g = FitLandmarkGeometry(poses, boxes, mapping.info);
  if (g)
    std::fprintf(stderr, "landmark %d (%s): on the ground at (%.2f, %.2f) m, box height x distance %.0f px m (%ld views)\n",
                 spec.id, spec.name.c_str(), g->position_in_world.x(), g->position_in_world.y(), g->size_px_m, g->views);
  else
    std::fprintf(stderr, "note: landmark %d (%s): its views do not fix its place (too few, or seen along one line): its "
                 "estimates get no geometry check\n", spec.id, spec.name.c_str());
  return g;
}

// Trains one landmark's estimator (saved into dir/landmark_<id> when kept), with its verdict
// line in report->verdicts and its coverage in *coverage.
LandmarkOutcome MapOneLandmark(const Recording& mapping, const LandmarkSpec& spec, const ViewStream* stream,
                               const std::vector<DetectionRow>& detections,
                               const std::filesystem::path& landmarks_json, const MapOptions& options,
                               const Lawn& lawn, const std::filesystem::path& dir, MapReport* report,
                               nlohmann::json* coverage) {
  const size_t views = stream ? stream->views.size() : 0;
  const long needed = options.landmark.min_views;
  if (long(views) < needed && options.drop_undetected) {
    std::fprintf(stderr, "warning: landmark %d (%s) was detected in only %zu frames (at least %ld needed): dropped\n",
                 spec.id, spec.name.c_str(), views, needed);
    report->verdicts.push_back(Verdict::Unusable("detected in " + std::to_string(views) + " mapping frames (at least " +
                                                     std::to_string(needed) + " needed)",
                                                 "retrain its detector, or define a region seen from more of the garden")
                                   .Line("map", spec.id, spec.name) +
                               " (dropped)");
    return {std::nullopt, {{"landmark", spec.id}, {"views", views}, {"reason", "detected in too few mapping frames"}}};
  }
  if (long(views) < needed)
    throw Error(landmarks_json.string() + ": landmark " + std::to_string(spec.id) + " ('" + spec.name + "') was detected in " +
                std::to_string(views) + " frames of " + mapping.dir.string() + " (at least " + std::to_string(needed) +
                " needed): retrain its detector or drop it");
  const std::vector<bool> mask = ValidationMask(stream->frames.size(), options.split);
  EstimatorEntry entry;
  entry.name = LandmarkEstimatorName(spec.id);
  entry.folder = "landmark_" + std::to_string(spec.id);
  entry.landmark_id = spec.id;
  const RowMatrix targets = TruthPositionsOf(mapping, stream->frames);
  coverage->push_back(LandmarkCoverage(spec.id, targets, lawn, options.coverage));
  std::fprintf(stderr, "training landmark %d (%s) on %zu views\n", spec.id, spec.name.c_str(), views);
  LandmarkSfaEstimator est = TrainLandmarkSfa(*stream, targets, mask, options.landmark, &entry.report);
  est.set_geometry(MappingGeometry(mapping, spec, detections));
  entry.report.constant_validation_median = ConstantGuessMedian(targets, mask);
  entry.weight = WeightFromValidationError(entry.report.validation_median);
  entry.verdict = MapVerdict(entry.report, options);
  const bool drop = !entry.verdict.ok() && !options.keep_weak;
  report->verdicts.push_back(entry.verdict.Line("map", spec.id, spec.name) + (drop ? " (dropped)" : ""));
  std::fprintf(stderr, "%s\n", report->verdicts.back().c_str());
  if (drop)
    return {std::nullopt, {{"landmark", spec.id}, {"views", views},
                           {"validation_median_m", entry.report.validation_median}, {"reason", entry.verdict.reason}}};
  est.Save(dir / entry.folder);
  return {entry, nullptr};
}

std::vector<std::string> ViewNormalizationNames(const std::vector<ViewNormalization>& modes) {
  std::vector<std::string> names;
  for (ViewNormalization n : modes) names.push_back(ViewNormalizationName(n));
  return names;
}

nlohmann::json LandmarkManifestOptions(const MapOptions& options, const ViewOptions& vo, const nlohmann::json& dropped) {
  return {{"split", {{"blocks", options.split.blocks}, {"validation_every", options.split.validation_every}}},
          {"view_size", vo.size}, {"colour", vo.colour}, {"dropped_landmarks", dropped},
          {"top_degrees", options.landmark.top_degrees},
          {"view_normalizations", ViewNormalizationNames(options.landmark.view_normalizations)},
          {"local_contrast_sigma", options.landmark.local_contrast_sigma},
          {"light_robust", options.landmark.light_robust},
          {"light_jitter", options.landmark.light_jitter},
          {"occluder_jitter", options.landmark.occluder_jitter},
          {"crop_jitter", options.landmark.crop_jitter}};
}

}  // namespace

MapReport MapLandmarkSfa(const Recording& mapping, const std::filesystem::path& landmarks_json,
                         const std::filesystem::path& detector_dir, const MapOptions& options,
                         const std::filesystem::path& out) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  RequireTruth(mapping);
  const std::vector<LandmarkSpec> specs = ReadLandmarks(landmarks_json);
  const LandmarkDetector detector = LoadDetectorFor(mapping, specs, detector_dir);
  const Lawn lawn = ReadLawn(mapping);
  AtomicDirectory dir(out, options.overwrite);
  MapReport report;
  report.coverage = TotalCoverage(mapping, lawn, options.coverage, dir.path());
  ViewOptions vo;
  vo.size = options.landmark.network.input_width;
  vo.colour = options.landmark.network.input_channels == 3;
  std::vector<DetectionRow> detections;
  const std::vector<ViewStream> streams = MappingViewStreams(mapping, detector, specs, vo, &detections);
  report.manifest.method = "landmark-sfa";
  report.manifest.camera = mapping.info.camera;
  nlohmann::json dropped = nlohmann::json::array(), landmark_coverage = nlohmann::json::array();
  for (const LandmarkSpec& spec : specs) {
    const ViewStream* stream = nullptr;
    for (const ViewStream& s : streams)
      if (s.landmark == spec.id) stream = &s;
    LandmarkOutcome o =
        MapOneLandmark(mapping, spec, stream, detections, landmarks_json, options, lawn, dir.path(), &report,
                       &landmark_coverage);
    if (o.kept) report.manifest.estimators.push_back(std::move(*o.kept));
    else dropped.push_back(std::move(o.dropped));
  }
  if (report.manifest.estimators.empty())
    throw Error(landmarks_json.string() + ": nothing to map: no landmark is left from " + mapping.dir.string() + " (" +
                std::to_string(dropped.size()) + " dropped: detected in fewer than " +
                std::to_string(options.landmark.min_views) + " frames, or weak; map --keep-weak keeps weak ones)");
  report.manifest.coverage = {{"total", report.coverage.ToJson()}, {"landmarks", landmark_coverage}};
  detector.Save(dir.path() / "detector");
  if (options.binary_prior) {
    std::fprintf(stderr, "training the binary-code prior\n");
    binary::BinaryPrior::Train(mapping, binary::BinaryPriorOptions()).Save(dir.path() / "binary_prior");
    report.manifest.prior_folder = "binary_prior";
  }
  report.manifest.detector_folder = "detector";
  report.manifest.options = LandmarkManifestOptions(options, vo, dropped);
  WriteManifest(dir.path(), report.manifest);
  dir.Commit();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.peak_rss_mb = PeakRssMb();
  return report;
}

}  // namespace slowmark
