#include "landmarks/detections.h"

#include <algorithm>

#include "core/parallel_for.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark {
namespace {
const std::vector<std::string> kColumns = {"frame", "landmark", "x", "y", "w", "h", "score"};

bool Before(const DetectionRow& a, const DetectionRow& b) {
  return a.frame != b.frame ? a.frame < b.frame : a.landmark < b.landmark;
}

void CheckHeader(const CsvReader& csv) {
  const auto& header = csv.header();
  for (size_t i = 0; i < kColumns.size(); ++i)
    if (i >= header.size() || header[i] != kColumns[i])
      ThrowAt(csv.path(), 1, kColumns[i], "missing column (the header is frame,landmark,x,y,w,h,score)");
  if (header.size() > kColumns.size())
    ThrowAt(csv.path(), 1, header[kColumns.size()], "unknown or extra column (the header is frame,landmark,x,y,w,h,score)");
}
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
  if (options.quiet) p.quiet = true;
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
  for (const DetectionRow& r : rows)
    csv.AddRow({std::to_string(r.frame), std::to_string(r.landmark), FormatFixed(r.box.x, 2), FormatFixed(r.box.y, 2),
                FormatFixed(r.box.w, 2), FormatFixed(r.box.h, 2), FormatFixed(r.score, 4)});
  return csv.str();
}

void WriteDetections(const std::filesystem::path& file, const std::vector<DetectionRow>& rows) {
  WriteFileAtomic(file, DetectionsCsv(rows));
}

std::vector<DetectionRow> ReadDetections(const std::filesystem::path& file) {
  const CsvReader csv(file, CheckHeader);
  std::vector<DetectionRow> rows;
  for (size_t row = 0; row < csv.rows(); ++row) {
    DetectionRow d;
    d.frame = csv.Integer(row, 0);
    if (d.frame < 0) csv.Fail(row, 0, "must be >= 0");
    const long id = csv.Integer(row, 1);
    if (id < 0 || id > 1000000) csv.Fail(row, 1, "must be in 0..1000000");
    d.landmark = int(id);
    d.box = {csv.NumberWithin(row, 2, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 3, kMaxPixelCoordinate, "px"),
               csv.NumberWithin(row, 4, kMaxPixelCoordinate, "px"), csv.NumberWithin(row, 5, kMaxPixelCoordinate, "px")};
    if (d.box.w <= 0) csv.Fail(row, 4, "must be > 0 px");
    if (d.box.h <= 0) csv.Fail(row, 5, "must be > 0 px");
    d.score = csv.Number(row, 6);
    if (!rows.empty() && !Before(rows.back(), d))
      csv.Fail(row, 1, "rows must be in increasing (frame, landmark) order without duplicates");
    rows.push_back(d);
  }
  return rows;
}

}  // namespace slowmark
