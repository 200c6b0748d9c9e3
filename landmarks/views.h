// Landmark views, the SFA layer's input (ICIAP 2022 §3.3 "Acquiring Landmark Views": "we
// resize each landmark's bounding box to have the same size as the biggest bounding box in
// its category and rescale the extracted image patch to 120 × 120 pixels. The output of this
// step generates an image stream for each landmark").
//
// A view: the detected box grown about its centre to the landmark's view box (the largest
// training box, LandmarkModel::view_w × view_h), cropped (wrapping across the seam of a
// panorama; rows above or below the image repeat the edge row) and resized to size × size
// (INTER_AREA when shrinking). Grey by default (the SFA network's default input), or BGR.
//
// A view stream folder (format "slowmark-landmark-views", version 2):
//   views.json          manifest: the recording, view size, channels, and per landmark its
//                       file, view box, count, sequence count, byte size and FNV-1a-64 checksum
//   landmark_<id>.bin   core/typed_arrays.h typed arrays (version 2), one entry per view in frame order:
//                         "frames"    i64 [N]        frame ids of the recording
//                         "sequences" i64 [N]        sequence index (0, 1, ...): a new sequence
//                                                    starts where consecutive views are more
//                                                    than max_sequence_gap recording frames apart
//                         "boxes"     f32 [N, 4]     the crop box x, y, w, h in pixels
//                         "scores"    f32 [N]        detection score
//                         "views"     u8 [N, size, size, channels]
// Sequences() gives the views as sfa::InMemoryViews wants them (one vector per sequence), so
// the derivative of SFA is never taken across a gap.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/recording.h"
#include "core/view_size.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/detections.h"
#include "landmarks/detector.h"

namespace slowmark {

// 1: arrays in the retired landmarks array format; 3 (2026-12-21): views.json is sealed with its
// own checksum (core/checksum.h).
inline constexpr int kViewsFormatVersion = 3;

struct ViewOptions {
  int size = kViewSide;        // view side, px
  bool colour = false;         // BGR views (else grey)
  int max_sequence_gap = 1;    // recording frames between consecutive views of one sequence (max 1000000)
  int threads = 0;             // worker threads (0 = all hardware threads); max 1024
  void Check() const;
};

// The view of `box` (grown about its centre to view_w × view_h px). image: 8-bit BGR.
cv::Mat ExtractView(const cv::Mat& image, const Box& box, double view_w, double view_h, bool panorama,
                    const ViewOptions& options);
// The crop box: `box` grown about its centre to view_w × view_h (x wrapped on a panorama).
Box ViewBox(const Box& box, double view_w, double view_h, double panorama_width);

struct ViewStream {
  int landmark = 0;
  std::string name;
  double view_w = 0, view_h = 0;   // crop size, px
  int size = kViewSide, channels = 1;
  std::vector<long> frames;        // frame ids
  std::vector<int> sequences;      // sequence index per view
  std::vector<Box> boxes;          // crop boxes
  std::vector<float> scores;
  std::vector<cv::Mat> views;      // size × size, CV_8UC1 or CV_8UC3
  // Views grouped by sequence, in order (cv::Mat headers share the pixels).
  std::vector<std::vector<cv::Mat>> Sequences() const;
};

// Views of every detection (one stream per landmark of the detector, frame order). With
// `boards`, each frame's anchor boards are hidden before the views are cut (a mapping run's
// views then look like a test run's, made without anchors; landmarks/anchor_boards.h).
std::vector<ViewStream> ExtractViewStreams(const Recording& recording, const std::vector<DetectionRow>& detections,
                                           const LandmarkDetector& detector, const ViewOptions& options,
                                           const AnchorBoards* boards = nullptr);
// The same with each landmark's view box given (a stream per entry, in this order), for views
// cut before a detector exists (boxes from labels: localize/quick_validation.h).
struct ViewBoxSize {
  int landmark = 0;
  std::string name;
  double view_w = 0, view_h = 0;  // crop size, px
};
std::vector<ViewStream> ExtractViewStreams(const Recording& recording, const std::vector<DetectionRow>& detections,
                                           const std::vector<ViewBoxSize>& landmarks, const ViewOptions& options,
                                           const AnchorBoards* boards = nullptr);

void WriteViewStreams(const std::filesystem::path& dir, const Recording& recording,
                      const std::vector<ViewStream>& streams, bool overwrite = true);
// Landmark ids in a view stream folder.
std::vector<int> ViewStreamLandmarks(const std::filesystem::path& dir);
// Reads one landmark's stream; throws Error naming the file on any inconsistency.
ViewStream ReadViewStream(const std::filesystem::path& dir, int landmark);

}  // namespace slowmark
