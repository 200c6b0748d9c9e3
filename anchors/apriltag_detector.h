// AprilTag anchors on libapriltag 3 (tag36h11 by default).
//
// Corners are in slowmark's pixel convention (core/camera.h: pixel centres at integers), in
// the original image's pixels whatever the upsampling and decimation.
// Panoramas: the image is padded on the right with a copy of its first columns, so a tag
// that crosses the 360-degree seam is seen whole; duplicates (a tag near the left edge is
// seen twice: same id, same place in x and y) are merged, and corners are reported with u in
// [0, width + pad). On pinhole images every detection is kept (tags of one id may repeat).
// Thread-safety: Detect() serializes on an internal mutex (libapriltag's detector keeps
// state); use one detector per thread for parallel detection.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "anchors/anchor_detector.h"

struct apriltag_detector;
struct apriltag_family;

namespace slowmark {

struct AprilTagOptions {
  std::string family = "tag36h11";  // tag36h11 | tag25h9 | tag16h5 | tagStandard41h12
  double decimation = 1.0;          // quad_decimate: >1 is faster, misses small tags
  double blur = 0.0;                // quad_sigma, px (Gaussian blur before quad search)
  int threads = 1;                  // libapriltag worker threads (max 1024)
  double min_decision_margin = 25;  // detections below this are dropped
  // Bit errors corrected when decoding (0..2). 2 is libapriltag's default; on tag36h11 (minimum
  // distance 11) it cannot confuse two tags. Measured before choosing it (2026-12, simulated
  // small seed 4242, sim18 seed 3, sim18 dusk+dynamic seed 4243, 200/40/200 frames): no wrong
  // id at 2 even with min_decision_margin 0, and 326 instead of 316 of 500 visible tags on
  // `small`. Cost: libapriltag's decode table, ~36 MB per detector (one per thread) instead of 1.
  int max_hamming = 2;
  // libapriltag's refine_edges: re-fit each quad edge to the strongest gradient near it.
  // Off reproduces libapriltag's test references (test/test_detection.c).
  bool refine_edges = true;
  double seam_pad_fraction = 0.1;   // panoramas: copy this fraction of the width past the seam
  // Upsampling before detection (1 = none). Small tags (3-4 px per cell, typical for tags
  // a few metres away on a 1440-px panorama) are found far more reliably on a 2x bilinear
  // upsample: libapriltag's quad fitting needs a few pixels per edge segment.
  int upsample = 2;
  void Check() const;
};

class AprilTagDetector : public AnchorDetector {
 public:
  explicit AprilTagDetector(const AprilTagOptions& options = {});
  ~AprilTagDetector() override;
  std::vector<AnchorDetection> Detect(const cv::Mat& image, bool panorama) const override;

 private:
  AprilTagOptions options_;
  apriltag_family* family_ = nullptr;
  apriltag_detector* detector_ = nullptr;
  mutable std::mutex mutex_;
};

}  // namespace slowmark
