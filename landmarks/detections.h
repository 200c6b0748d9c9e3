// Landmark detections over a recording, and detections.csv.
//
// detections.csv header: frame,landmark,x,y,w,h,score
//   one best box per landmark per frame (landmarks/detector.h), only accepted boxes (score >=
//   the landmark's calibrated threshold) unless all = true; x,y,w,h in image pixels as in
//   labels.csv; score = the SVM score. Rows in increasing (frame, landmark) order.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/recording.h"
#include "landmarks/detector.h"

namespace slowmark {

struct DetectionRow {
  long frame = 0;
  int landmark = 0;
  Box box;         // pixels
  double score = 0;
};

struct DetectRecordingOptions {
  bool all = false;    // also rows below the threshold (the best box of every landmark, every frame)
  int threads = 0;     // worker threads (0 = all hardware threads); max 1024
  void Check() const;
};

// Runs the detector on every frame (in parallel).
std::vector<DetectionRow> DetectRecording(const Recording& recording, const LandmarkDetector& detector,
                                          const DetectRecordingOptions& options);

std::string DetectionsCsv(std::vector<DetectionRow> rows);
void WriteDetections(const std::filesystem::path& file, const std::vector<DetectionRow>& rows);
// Throws Error naming file, line and field.
std::vector<DetectionRow> ReadDetections(const std::filesystem::path& file);

}  // namespace slowmark
