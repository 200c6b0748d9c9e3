// Labels carried through odometry into the frames where the anchor is too small to detect
// (ICIAP 2022 §3.1: the anchors' labels annotate "the rest of the recorded images"; this
// extends them to the far views around each labelled stretch; docs/design.md §5).
//
// Why: a tag is detected only from a few metres, so a landmark's labels are its near views.
// On sim18 the shed window is visible in 928 frames of the bench's mapping run but labelled in
// 82; its tag is under 7 px high in 80 % of the frames where it is visible. A detector trained
// with the window's far views as well (the simulator's truth, as a ceiling) found it in 80.3 %
// of the test frames at 96.2 % precision, against 72.5 % at 81.8 % from the near labels alone
// (docs/results/HISTORY.md, 2026-12-18).
//
// Model: the landmark is a vertical rectangle in the odometry frame (centre x, y; direction
// theta along it; width; bottom and top heights, m), fitted by Gauss-Newton so that its
// projected boxes (camera model and mounting, camera_height over flat ground, camera level)
// match the labels of one cluster (labelled frames less than cluster_gap frames apart). The
// start: the labels' centre rays intersected (least squares, needs min_parallax of viewing
// directions), the rectangle across the mean line of sight, sizes from the boxes' angles.
// A cluster whose fit misses its labels by more than max_fit_error (odometry drifts or slips
// over a long stretch: on sim18 the door's first 419 frames, 10.1 px RMS at a 57 px median
// height) is halved at the middle of its frame span and each half fitted, recursively.
// Fill: from each labelled frame next to unlabelled ones, frame by frame outwards (forwards
// and backwards, at most max_frames), the rectangle is projected from that frame's odometry
// pose; the predicted box, shifted by the offset the previous fill measured (odometry drifts:
// on sim18 its heading error is ~2° after 100 frames, 8 px of a 1440 px panorama), is matched
// against the source label's appearance (its box with `context` around it, cut and matched to
// sub-pixel accuracy, resized to the prediction) by normalised cross-correlation within
// ± search × its size. (Taking each good match's appearance as the next template instead
// followed the view better on a synthetic checker, but drifted off the landmarks on sim18:
// 23 % of the window's filled labels met the truth at IoU 0.5, against 100 %.) A match scoring at
// least min_ncc gives a label of the predicted size there; a walk stops at a labelled frame,
// after max_misses misses in a row (occlusion or drift), when the box's width or height falls
// under min_box_side,
// leaves the image rows, or the camera is behind the rectangle's plane. A frame reached from
// both sides keeps the better match.
#pragma once

#include <vector>

#include "core/recording.h"
#include "landmarks/labels.h"

namespace slowmark {

struct OdometryFillOptions {
  int max_frames = 1200;        // frames a walk may go beyond its label (4 min at 5 fps; 300 before 2026-12-18); max 1000000
  int cluster_gap = 100;        // labelled frames closer than this share one rectangle fit (max 1000000)
  int min_cluster_labels = 5;   // clusters with fewer labels are not fitted (max 1000000)
  double min_parallax = 0.05;   // rad: RMS spread of a cluster's viewing directions (triangulation)
  double max_fit_error = 0.15;  // RMS box-edge error of the fit, in median label heights
  double min_box_side = 6;      // px: no label narrower or lower (the detector's cells are 4 px)
  double context = 1.5;         // the template covers the box grown by this about its centre
  double min_ncc = 0.75;        // normalised cross-correlation a match needs
  double search = 0.6;          // search ± this × the box size (+ 3 px) around the prediction
  int max_misses = 50;          // misses in a row that end a walk (10 s at 5 fps: occlusions, oblique passages;
                                // 4 before 2026-12-18); max 1000000
  int threads = 0;              // worker threads (0 = all hardware threads); max 1024
  void Check() const;
};

struct OdometryFillReport {
  std::vector<int> landmarks;        // landmark ids, increasing
  std::vector<int> clusters;         // label clusters per landmark
  std::vector<int> clusters_fitted;  // of those, fitted within max_fit_error
  std::vector<double> fit_error_px;  // worst fitted cluster's RMS box-edge error, px (0: none)
  std::vector<long> filled;          // labels added per landmark
  // What `landmarks label` prints: one line per landmark, the labels filled and the fits.
  std::string BriefReport() const;
};

// The labels plus those filled (source kOdometry), in (frame, landmark) order. Throws Error
// when the recording has no odometry or labels name frames it does not have.
std::vector<LabelRow> FillLabelsByOdometry(const Recording& recording, const std::vector<LabelRow>& labels,
                                           const OdometryFillOptions& options, OdometryFillReport* report = nullptr);

}  // namespace slowmark
