#include "localize/pipeline.h"

#include <chrono>
#include <fstream>
#include <map>
#include <opencv2/core/utility.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "landmarks/detections.h"
#include "landmarks/landmark_spec.h"
#include "localize/binary/binary_prior.h"
#include "localize/fusion.h"

namespace slowmark {

void MapOptions::Check() const {
  CheckOption(method == "landmark-sfa" || method == "fourier-sfa", "MapOptions", "method",
              "must be landmark-sfa or fourier-sfa", method);
  split.Check();
  fourier.Check();
  landmark.Check();
  CheckOption(batch >= 1, "MapOptions", "batch", "must be >= 1", batch);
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
  AtomicDirectory dir(out, options.overwrite);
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
  MapReport report;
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
RowMatrix TargetsOf(const Recording& rec, const std::vector<long>& frames) {
  std::map<long, const Pose2*> by_frame;
  for (const FrameRecord& f : rec.frames) by_frame[f.frame] = &*f.truth;
  RowMatrix t(long(frames.size()), 2);
  for (size_t i = 0; i < frames.size(); ++i) t.row(long(i)) << by_frame.at(frames[i])->x, by_frame.at(frames[i])->y;
  return t;
}
}  // namespace

MapReport MapLandmarkSfa(const Recording& mapping, const std::filesystem::path& landmarks_json,
                         const std::filesystem::path& detector_dir, const MapOptions& options,
                         const std::filesystem::path& out) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  RequireTruth(mapping);
  const std::vector<LandmarkSpec> specs = ReadLandmarks(landmarks_json);
  const LandmarkDetector detector = LandmarkDetector::Load(detector_dir);
  const CameraModel& cam = detector.camera();
  if (cam.type != mapping.info.camera.type || cam.width != mapping.info.camera.width || cam.height != mapping.info.camera.height)
    throw Error((detector_dir / "model.json").string() + ": field 'camera': the detector was trained on " +
                std::to_string(cam.width) + "x" + std::to_string(cam.height) + " images, the recording has " +
                std::to_string(mapping.info.camera.width) + "x" + std::to_string(mapping.info.camera.height));
  for (const LandmarkSpec& s : specs) detector.model(s.id);  // every defined landmark has a detector model
  AtomicDirectory dir(out, options.overwrite);
  DetectRecordingOptions dro;
  dro.quiet = DefaultProgressOptions().quiet;
  const std::vector<DetectionRow> detections = DetectRecording(mapping, detector, dro);
  ViewOptions vo;
  vo.size = options.landmark.network.input_width;
  vo.colour = options.landmark.network.input_channels == 3;
  vo.quiet = dro.quiet;
  // The mapping run's views with its anchor boards hidden, as the detector was trained: the test
  // runs have none. Each detection places its landmark's board through the spec.
  std::vector<LabelRow> placed;
  for (const DetectionRow& d : detections) placed.push_back({d.frame, d.landmark, d.box, AnchorSource::kDetector});
  const AnchorBoardOptions& bo = detector.options().anchor_boards;
  const AnchorBoards boards = bo.hide ? AnchorBoards(mapping, placed, specs, {}, bo) : AnchorBoards();
  const std::vector<ViewStream> streams = ExtractViewStreams(mapping, detections, detector, vo, &boards);
  MapReport report;
  report.manifest.method = "landmark-sfa";
  report.manifest.camera = mapping.info.camera;
  nlohmann::json dropped = nlohmann::json::array();
  for (const LandmarkSpec& spec : specs) {
    const ViewStream* stream = nullptr;
    for (const ViewStream& s : streams)
      if (s.landmark == spec.id) stream = &s;
    const size_t views = stream ? stream->views.size() : 0;
    if (long(views) < options.landmark.min_views && options.drop_undetected) {
      std::fprintf(stderr, "warning: landmark %d (%s) was detected in only %zu frames (at least %ld needed): dropped\n",
                   spec.id, spec.name.c_str(), views, options.landmark.min_views);
      dropped.push_back({{"landmark", spec.id}, {"views", views}});
      continue;
    }
    if (long(views) < options.landmark.min_views)
      throw Error(landmarks_json.string() + ": landmark " + std::to_string(spec.id) + " ('" + spec.name + "') was detected in " +
                  std::to_string(views) + " frames of " + mapping.dir.string() +
                  " (at least " + std::to_string(options.landmark.min_views) + " needed): retrain its detector or drop it");
    const std::vector<bool> mask = ValidationMask(stream->frames.size(), options.split);
    EstimatorEntry entry;
    entry.name = LandmarkEstimatorName(spec.id);
    entry.folder = "landmark_" + std::to_string(spec.id);
    entry.landmark_id = spec.id;
    std::fprintf(stderr, "training landmark %d (%s) on %zu views\n", spec.id, spec.name.c_str(), stream->views.size());
    const LandmarkSfaEstimator est =
        TrainLandmarkSfa(*stream, TargetsOf(mapping, stream->frames), mask, options.landmark, &entry.report);
    entry.weight = WeightFromValidationError(entry.report.validation_median);
    est.Save(dir.path() / entry.folder);
    report.manifest.estimators.push_back(entry);
  }
  if (report.manifest.estimators.empty())
    throw Error(landmarks_json.string() + ": every landmark was detected in fewer than " +
                std::to_string(options.landmark.min_views) + " frames of " + mapping.dir.string() + ": nothing to map");
  detector.Save(dir.path() / "detector");
  if (options.binary_prior) {
    std::fprintf(stderr, "training the binary-code prior\n");
    binary::BinaryPrior::Train(mapping, binary::BinaryPriorOptions()).Save(dir.path() / "binary_prior");
    report.manifest.prior_folder = "binary_prior";
  }
  report.manifest.detector_folder = "detector";
  report.manifest.options = {{"split", {{"blocks", options.split.blocks}, {"validation_every", options.split.validation_every}}},
                             {"view_size", vo.size}, {"colour", vo.colour}, {"dropped_landmarks", dropped},
                             {"top_degrees", options.landmark.top_degrees},
                             {"view_normalizations", options.landmark.view_normalizations},
                             {"light_robust", options.landmark.light_robust}};
  WriteManifest(dir.path(), report.manifest);
  dir.Commit();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.peak_rss_mb = PeakRssMb();
  return report;
}

}  // namespace slowmark
