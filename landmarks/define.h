// Setting a landmark spec once (ICIAP 2022 §3.1, the ways a) to c); docs/design.md §5):
//   (a) DefineFromBox     a box drawn in one frame, relative to the anchor's box in that frame
//       DefineFromBoxes   boxes drawn in a few frames: the medians of their offsets and sizes
//   (c) DefineFromOffset  a named fixed offset: the region adjacent to the anchor above,
//                         below, left or right of it, `size` anchor boxes large
//       DefineRandom      N random regions around the anchor (the scaling experiment, §4.3)
//   (b) DefineAuto        the most distinctive region around the anchor (criterion below)
//
// Every mode checks that the anchor id occurs in anchors.csv (else Error "unknown anchor id")
// and that the region lies inside the image in at least one frame where the anchor is known
// (else Error "falls outside every frame"). Regions of the random and auto modes never
// overlap the anchor's own box (the anchor is removed from the scene after learning).
//
// The --auto criterion (docs/landmarks.md): candidate regions on a ring of positions around
// the anchor (centre offsets up to max_offset anchor boxes, sizes in candidate_sizes) are
// sampled in up to sample_frames frames where the anchor is detected. In each frame the
// candidate's grey patch is matched by normalized cross-correlation
// against its own image row band (seam-wrapped on panoramas; mean and contrast normalized), excluding the neighbourhood of
// its true position. Distinctiveness in that frame = 1 − (best correlation elsewhere),
// or 0 when the patch is flat (grey-level std < min_contrast). A candidate's score is the
// median over frames; a region of brick wall or lawn that repeats along the image scores
// low, a window or a door scores high. The most distinctive candidates are then checked in
// turn as `define` checks any region (landmark_check.h: in the image often enough, not moving
// against the tag's plane): the first whose verdict is ok is chosen, else the best weak one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "landmarks/landmark_spec.h"

namespace slowmark {

struct DefineContext {
  const Recording* recording = nullptr;
  const std::vector<AnchorRow>* anchors = nullptr;
  int anchor = 0;        // anchor id
  int id = -1;           // landmark id (< 0: the caller assigns the next free one)
  std::string name;      // landmark name (empty: "<mode> <n> of anchor <a>")
  // (a) only: measure the drawn boxes on the tag's wall ("wall" geometry, landmark_region.h)
  // when every drawn frame has the tag's corners; false = anchor-box units (the paper's).
  bool wall_geometry = true;
};

// (a) `box_in_image` drawn in frame `frame` (a frame id).
LandmarkSpec DefineFromBox(const DefineContext& context, long frame, const Box& box_in_image);

// (a) from boxes drawn in several frames: each box gives an offset and a size relative to the
// anchor's box in its frame, and the spec takes their medians (sizes: the median of the log
// ratios). Why: one frame's box carries that view's landmark-to-anchor ratio, which varies with
// the viewpoint by 10-20 % (perspective on an oblique wall); a close view, where a user would
// naturally draw, is the most extreme one (docs/results/HISTORY.md, 2026-12-15). With one box
// this is DefineFromBox. With context.wall_geometry and the tag's corners in every drawn frame
// the offsets and sizes are measured on the tag's wall (tag sides, spec.geometry = "wall"),
// else in anchor-box units. Errors as DefineFromBox, for each box. The provenance ("defined")
// keeps every box and how far the boxes disagree: "offset_spread", the largest distance of a
// box's centre offset from the median (anchor-box units), and "size_spread", the largest
// factor between a box's size ratio and the median's (1 = all agree).
struct DrawnBox {
  long frame = 0;  // frame id
  Box box;         // pixels, in that frame
};
LandmarkSpec DefineFromBoxes(const DefineContext& context, const std::vector<DrawnBox>& drawn);

// (c) `where` = above | below | left | right; `size` = side in anchor-box units (> 0).
LandmarkSpec DefineFromOffset(const DefineContext& context, const std::string& where, double size);

struct RandomRegionOptions {
  int count = 10;               // regions to draw
  double min_size = 0.8;        // region side, anchor-box units
  double max_size = 2.0;        // region side, anchor-box units
  double max_offset = 3.0;      // largest centre offset, anchor-box units
  double min_in_image = 0.5;    // fraction of the anchor's frames where the region must lie in the image
  std::uint64_t random_seed = 1;
  void Check() const;
};
std::vector<LandmarkSpec> DefineRandom(const DefineContext& context, const RandomRegionOptions& options);

struct AutoRegionOptions {
  std::vector<double> candidate_sizes = {1.0, 1.5, 2.0};  // region sides, anchor-box units
  double max_offset = 2.5;     // largest centre offset, anchor-box units
  double offset_step = 0.5;    // grid step of candidate centres, anchor-box units
  int sample_frames = 12;      // frames (largest anchor boxes first, spread over the recording)
  double min_contrast = 8.0;   // grey levels: flatter patches score 0
  double min_in_image = 0.5;   // fraction of the anchor's frames where the region must lie in the image
  double min_box_px = 12.0;    // sample frames need an anchor at least this many pixels high
  int checked_candidates = 8;  // the most distinctive candidates checked (landmark_check.h) in turn
  // Checking stops once this many candidates are ok (1..checked_candidates): the caller may
  // rank those further (`landmarks define --auto` by a quick SFA validation, localize/quick_validation.h).
  int ok_candidates = 1;
  void Check() const;
};
struct AutoCandidate {
  LandmarkSpec spec;          // named and defined as `spec` of AutoChoice would be
  double score = 0;           // distinctiveness in [0, 1]
  bool ok = false;            // its region check's verdict is ok
};
struct AutoChoice {
  LandmarkSpec spec;          // the first ok candidate, else the best weak one
  double score = 0;           // distinctiveness in [0, 1]
  int candidates = 0;         // candidates scored
  std::vector<AutoCandidate> checked;  // in the order checked: most distinctive first
};
AutoChoice DefineAuto(const DefineContext& context, const AutoRegionOptions& options);

// Distinctiveness of `box` in one image (the per-frame term of the --auto criterion).
double Distinctiveness(const cv::Mat& grey, const Box& box, bool panorama, double min_contrast);

// Appends specs to `existing`, giving those with id < 0 the next free ids; throws Error on a
// duplicate id.
std::vector<LandmarkSpec> AppendSpecs(std::vector<LandmarkSpec> existing, std::vector<LandmarkSpec> added);

}  // namespace slowmark
