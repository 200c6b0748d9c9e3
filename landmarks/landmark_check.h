// The checks of a landmark region before anything is trained on it (issue 22, "a verdict per
// landmark at every step"; ICIAP 2022 §3.1 warns against "a section of brick wall from a
// larger brick wall"). On the frames where the region is labelled from its anchor
// (GenerateLabels: detector and tracker rows, no odometry fill):
//
//  in_image         the share of the anchor's frames in which the region lies inside the image
//                   (a region mostly cut off by the image's edge gets few labels);
//  distinctiveness  the median over up to sample_frames frames of define.h's Distinctiveness,
//                   the largest over the CIELab channels (1 − the best normalized
//                   cross-correlation of the region's patch elsewhere in its row band; a
//                   repeated texture, lawn or plain wall scores low, and an object that stands
//                   out only by its colour still scores high in a chroma channel);
//  parallax         whether the region lies in the anchor's plane, as its labels assume: the
//                   region's patch in a frame is searched for in a frame `parallax_gap` frames
//                   later, over its label box there grown by half its size on each side; the
//                   shift of the best match from the label box, in units of the box's larger
//                   side, is its parallax. The median over the frame pairs: near 0 for a region
//                   on the anchor's wall, large for sky, background or a bush in front of the
//                   wall, whose content moves against the labels.
//
// Verdict: unusable when distinctiveness < unusable_distinctiveness or in_image <
// unusable_in_image; weak when distinctiveness < weak_distinctiveness, in_image <
// weak_in_image or parallax > weak_parallax; else ok.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "core/verdict.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"

namespace slowmark {

struct LandmarkCheckOptions {
  int sample_frames = 12;            // frames scored (largest label boxes first, spread over the run); max 1000000
  double min_box_px = 12;            // sampled labels are at least this high, px
  double min_contrast = 8;           // grey levels: a flatter patch scores 0 (define.h)
  int parallax_gap = 10;             // frames between the two views of a parallax pair (max 1000000)
  double unusable_distinctiveness = 0.08;
  double weak_distinctiveness = 0.2;
  double unusable_in_image = 0.05;   // share of the anchor's frames
  double weak_in_image = 0.25;
  double weak_parallax = 0.3;        // median shift, in units of the box's larger side
  void Check() const;
};

struct LandmarkCheck {
  int landmark = 0;
  std::string name;
  long anchor_frames = 0;        // frames where the anchor is known
  long labelled_frames = 0;      // of those, frames where the region is in the image
  double in_image = 0;           // labelled / anchor frames
  double distinctiveness = 0;    // 0..1, median over the sampled frames
  int distinctiveness_frames = 0;
  double parallax = 0;           // median shift, box sides; 0 when no pair could be measured
  int parallax_pairs = 0;
  Verdict verdict;
  nlohmann::json ToJson() const;
};

LandmarkCheck CheckLandmarkRegion(const Recording& recording, const std::vector<AnchorRow>& anchors,
                                  const LandmarkSpec& spec, const LandmarkCheckOptions& options = {});

// `landmarks label`'s verdict on one landmark's labels: their count, and the area they were
// labelled from (core/coverage.h: the share of the lawn within 0.5 m of the labelled frames'
// truth positions, or odometry positions where the recording has no truth; not measured when
// it has neither). Unusable without labels; weak with fewer than min_labels (map needs 50
// detected views, and the detector learns a landmark from few views badly) or when the area
// is below min_area_share (the detector and the map learn it from one corner of the garden).
// The spread of the region's appearance is measured on up to spread_samples labels, evenly
// spaced: each labelled box is cropped, resized to 16 x 16 grey and normalised (zero mean, unit
// norm); the spread is the median of 1 - NCC between each crop and the mean crop (0: every
// view alike, as from one place; towards 1: views share little, as when labels drift off the
// landmark). It is reported and stored, not judged: no threshold was tuned for it.
struct LabelCheckOptions {
  long min_labels = 100;  // max 1000000
  double min_area_share = 0.05;
  int spread_samples = 60;       // labels decoded for the appearance spread; 0 = not measured (max 1000000)
  void Check() const;
};
struct LabelCheck {
  int landmark = 0;
  long labels = 0;
  double area_share = -1;  // share of the lawn; < 0: not measured
  double area_m2 = 0;
  double appearance_spread = -1;  // median 1 - NCC to the mean view; < 0: not measured
  int appearance_samples = 0;
  Verdict verdict;
  nlohmann::json ToJson() const;
};
LabelCheck CheckLabels(const Recording& recording, const std::vector<LabelRow>& labels, int landmark,
                       const LabelCheckOptions& options = {});

// `landmarks train`'s verdict on one landmark's detector model, from its held-out labelled
// frames (LandmarkModel::validation_*): unusable when no frame was held out or the recall is
// below 0.3; weak when the recall is below 0.8 or the precision below 0.9; else ok.
Verdict TrainVerdict(long validation_frames, double recall, double precision);

}  // namespace slowmark
