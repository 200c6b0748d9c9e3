#include "landmarks/detections.h"

#include <algorithm>

#include "core/parallel_for.h"
#include "core/atomic_file.h"
#include "core/box_rows.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark {
namespace {
const std::vector<std::string> kColumns = {"frame", "landmark", "x", "y", "w", "h", "score"};

bool Before(const DetectionRow& a, const DetectionRow& b) { return BoxRowBefore(a.frame, a.landmark, b.frame, b.landmark); }

void CheckHeader(const CsvReader& csv) { CheckBoxRowHeader(csv, kColumns, kColumns.size()); }
}  // namespace

void DetectRecordingOptions::Check() const {
  CheckOption(threads >= 0 && threads <= kMaxThreads, "DetectRecordingOptions", "threads", "must be 0..1024", threads);
}

std::vector<DetectionRow> DetectRecording(const Recording& recording, const LandmarkDetector& detector,
                                          const DetectRecordingOptions& options) {
  options.Check();
  const CameraModel& cam = recording.info.camera;
  const CameraModel& trained = detector.camera();
  if (cam.width != trained.width || cam.height != trained.height || cam.type != trained.type)
    throw Error("detect: the recording " + recording.dir.string() + " has a " + ToString(cam.type) + " " +
                std::to_string(cam.width) + "x" + std::to_string(cam.height) + " camera, the detector was trained on " +
                ToString(trained.type) + " " + std::to_string(trained.width) + "x" + std::to_string(trained.height));
  std::vector<std::vector<DetectionRow>> per_frame(recording.frames.size());
  ProgressOptions p = DefaultProgressOptions();
  Progress progress("detect landmarks", long(recording.frames.size()), p);
  ParallelFor(int(recording.frames.size()), options.threads, [&](int i) {
    for (const LandmarkDetection& d : detector.DetectBest(recording.LoadImage(size_t(i))))
      if (d.accepted || options.all)
        per_frame[size_t(i)].push_back({recording.frames[size_t(i)].frame, d.landmark, d.box, d.score});
    progress.Advance();
  });
  progress.Finish();
  std::vector<DetectionRow> rows;
  for (const auto& f : per_frame) rows.insert(rows.end(), f.begin(), f.end());
  return rows;
}

std::string DetectionsCsv(std::vector<DetectionRow> rows) {
  std::stable_sort(rows.begin(), rows.end(), Before);
  CsvWriter csv(kColumns);
  for (const DetectionRow& r : rows) {
    std::vector<std::string> fields = BoxRowFields(r.frame, r.landmark, r.box);
    fields.push_back(FormatFixed(r.score, 4));
    csv.AddRow(fields);
  }
  return csv.str();
}

void WriteDetections(const std::filesystem::path& file, const std::vector<DetectionRow>& rows) {
  WriteFileAtomic(file, DetectionsCsv(rows));
}

std::vector<DetectionRow> ReadDetections(const std::filesystem::path& file) {
  const CsvReader csv(file, CheckHeader);
  std::vector<DetectionRow> rows;
  for (size_t row = 0; row < csv.rows(); ++row) {
    const BoxRow b = ParseBoxRow(csv, row);
    DetectionRow d{b.frame, b.id, b.box, csv.Number(row, 6)};
    if (!rows.empty()) CheckBoxRowOrder(csv, row, {rows.back().frame, rows.back().landmark, {}}, b, "landmark");
    rows.push_back(d);
  }
  return rows;
}

}  // namespace slowmark
