#include "localize/pipeline.h"

#include <chrono>
#include <fstream>
#include <opencv2/core/utility.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "localize/fusion.h"

namespace slowmark {

void MapOptions::Check() const {
  CheckOption(method == "landmark-sfa" || method == "fourier-sfa", "MapOptions", "method",
              "must be landmark-sfa or fourier-sfa", method);
  split.Check();
  fourier.Check();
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
  const std::vector<bool> mask = ValidationMask(frames, frames.front(), long(frames.size()), options.split);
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

}  // namespace slowmark
