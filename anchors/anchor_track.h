// Anchor tracks over a recording (ICIAP 2022 §3.1: "If YOLOv3 fails to recognize the anchors
// in some images, we run an object tracker to obtain the bounding boxes of anchors in the
// missing frames"; docs/design.md §5 anchors).
//
// Stages:
//   1. DetectAnchors: the anchor detector on every frame (in parallel, one detector per
//      thread); per frame and id the detection with the best score is kept.
//   2. FillAnchorGaps: detections are linked by anchor id into a track. A gap of at most
//      max_gap missed frames between two detections is filled by an OpenCV tracker (CSRT or
//      KCF from opencv_contrib), run forwards from the detection before the gap and backwards
//      from the one after it. Each direction is kept only when its box at the far detection
//      still overlaps that detection (IoU >= min_end_iou): a fill that drifted is dropped.
//      Where both directions are kept, the boxes are blended linearly with the distance to
//      each end, so each end's drift is weighted down where it is largest. Longer gaps and
//      the ends of a track are extended by at most max_extension frames (unverified, score 0).
//      Any fill stops early when the tracker reports failure, its box leaves the image
//      vertically or its area changes by more than max_area_change against the start box.
//   Panoramas: the tracker runs on the panorama rolled so that the start box is in the middle
//   column, so a track crossing the 360-degree seam is continuous; boxes come back with x in
//   [0, width).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "anchors/anchor_detector.h"
#include "anchors/anchors_csv.h"
#include "core/recording.h"

namespace slowmark {

struct AnchorTrackOptions {
  bool track = true;              // fill detector gaps with the tracker
  std::string tracker = "csrt";   // csrt | kcf (OpenCV contrib trackers)
  int max_gap = 25;               // frames: longest gap between two detections that is filled (verified); max 1000000
  int max_extension = 3;          // frames: unverified fill past a track's end or into a longer gap (0 = none); max 1000000
  double min_end_iou = 0.3;       // a fill must reach the closing detection with at least this IoU
  double max_area_change = 2.5;   // a fill stops when its box area changes by more than this factor
  int upsample = 2;               // the tracker sees frames scaled up by this factor (small tags)
  int threads = 0;                // worker threads for detection and tracking (0 = all hardware threads); max 1024
  void Check() const;
};

struct AnchorTrackReport {
  long frames = 0;            // frames in the recording
  long detections = 0;        // detector rows
  long tracked = 0;           // tracker rows
  long gaps = 0;              // gaps met (between detections, and track ends)
  long fills_rejected = 0;    // fill directions dropped because they drifted from the closing detection
};

// Makes a fresh detector (one per worker thread).
using AnchorDetectorFactory = std::function<std::unique_ptr<AnchorDetector>()>;

// Stage 1: runs the detector on every frame of the recording; rows sorted by (frame, id).
std::vector<AnchorRow> DetectAnchors(const Recording& recording, const AnchorDetectorFactory& make_detector,
                                     const AnchorTrackOptions& options);

// Stage 2: adds tracker rows to detector rows (which must name frames of the recording).
std::vector<AnchorRow> FillAnchorGaps(const Recording& recording, const std::vector<AnchorRow>& detections,
                                      const AnchorTrackOptions& options, AnchorTrackReport* report = nullptr);

// Both stages (stage 2 only when options.track).
std::vector<AnchorRow> TrackAnchors(const Recording& recording, const AnchorDetectorFactory& make_detector,
                                    const AnchorTrackOptions& options, AnchorTrackReport* report = nullptr);

// WrapX (x into [0, width) on a panorama) is in core/geometry.h.

}  // namespace slowmark
