// Landmark labels from anchors (ICIAP 2022 §3.1: "The system then uses the instances of
// detected anchors and a specified offset to automatically annotate the landmarks in the
// rest of the recorded images"), labels.csv, and YOLO / COCO export.
//
// labels.csv header: frame,landmark,x,y,w,h,source
//   frame     a frame id of the recording
//   landmark  landmark id (landmarks.json)
//   x,y,w,h   box in image pixels (top-left, size); on a panorama x in [0, width) and a box
//             crossing the seam has x + w > width
//   source    detector | tracker: the anchor row it came from; odometry: carried from the
//             labels around it through odometry (landmarks/odometry_fill.h)
// One row per (frame, landmark), in increasing (frame, landmark) order.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "landmarks/landmark_spec.h"

namespace slowmark {

struct LabelRow {
  long frame = 0;
  int landmark = 0;
  Box box;  // pixels
  AnchorSource source = AnchorSource::kDetector;
};

struct LabelReport {
  std::vector<int> landmarks;         // landmark ids, in spec order
  std::vector<long> labels;           // labels per landmark
  std::vector<long> anchor_frames;    // frames where the landmark's anchor is known
  std::vector<long> outside;          // of those, frames where the region leaves the image
  // What `landmarks label` prints: one line per landmark with its counts.
  std::string BriefReport() const;
};

// A label for every frame where the landmark's anchor is known and its region lies inside the
// image (BoxInImage). Throws Error when a spec names an anchor that anchors.csv never has,
// or when an anchor row names a frame the recording does not have.
std::vector<LabelRow> GenerateLabels(const Recording& recording, const std::vector<AnchorRow>& anchors,
                                     const std::vector<LandmarkSpec>& specs, LabelReport* report = nullptr);

std::string LabelsCsv(std::vector<LabelRow> rows);
void WriteLabels(const std::filesystem::path& file, const std::vector<LabelRow>& rows);
// Throws Error naming file, line and field (bad numbers, unknown source, w/h <= 0, duplicate
// or out-of-order rows).
std::vector<LabelRow> ReadLabels(const std::filesystem::path& file);
// Throws Error naming the labels file and line of the first row whose frame the recording
// does not have.
void CheckLabelFrames(const std::vector<LabelRow>& labels, const std::filesystem::path& labels_file,
                      const Recording& recording);

// YOLO: <dir>/labels/<image stem>.txt per frame with labels ("class cx cy w h", normalized
// to the image size; a box crossing the seam is split in two at the seam), <dir>/classes.txt
// (one landmark name per line; class k = the k-th landmark in spec order) and
// <dir>/images.txt (absolute image paths, one per labelled frame). Written atomically.
void ExportYolo(const Recording& recording, const std::vector<LabelRow>& labels,
                const std::vector<LandmarkSpec>& specs, const std::filesystem::path& dir);
// COCO detection JSON: images (id = frame id, file_name, width, height), categories
// (id = landmark id, name), annotations (bbox [x, y, w, h]; seam-crossing boxes split in two).
void ExportCoco(const Recording& recording, const std::vector<LabelRow>& labels,
                const std::vector<LandmarkSpec>& specs, const std::filesystem::path& file);

}  // namespace slowmark
