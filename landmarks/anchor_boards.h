// Anchor boards hidden in the training frames (ICIAP 2022 §3.1: the detector is trained on the
// recording with the anchors and must find the landmarks "after the anchors are removed";
// docs/design.md §5 landmarks).
//
// Why: a landmark is defined next to its anchor, so the tag's white board stands beside it in
// every labelled frame. On sim18 each board is 0.3-0.4 tag sides from its landmark, inside or
// at the edge of the template's context (1.25 × the box), and a detector trained on those
// frames learns a white board that the test runs, made without anchors, never show. Hiding the
// boards in the training frames raised the gate's recall on the bench from 86.3 to 91.0 %
// (overcast 74.4 to 84.1 %; docs/results/HISTORY.md, 2026-12-18).
//
// Where the boards are, per training frame:
//   - from anchors.csv where given: the tag's four corners (detector rows) or its box;
//   - else from each label, by inverting its spec (landmarks/landmark_spec.h): the tag's box is
//     the label's box moved back by the offset and divided by the size, in box units (also for
//     "wall" specs: tag sides on the wall are box units in a frontal view, and an oblique view
//     compresses both alike). This covers the frames the labels were carried into by the tracker
//     or the odometry, where no tag was detected.
// The board is the tag's square grown to [-left, right] × [-top, bottom] tag sides about its
// centre (u right, v down): by default a tag printed at the top of portrait paper 1.25 sides
// wide and 1.77 high, as the simulator's boards (docs/simulator.md), plus 0.1 side.
//
// How: the board's quad is filled with the texture beside it, shifted horizontally by 1.15 ×
// the quad's width away from the landmark (walls, fences and hedges repeat along the row; an
// inpainted smear is a blob at a fixed offset from the landmark that the detector learns
// instead of the board), blended with a feathered mask. Label boxes of the frame are never
// changed. On a panorama the quad and its source wrap across the seam.
//
// Positives and the calibration frames see the boards hidden. Hard negative mining alternates:
// odd rounds scan the frames as recorded (`mine_shown`), so that the board itself becomes a
// negative. `slowmark map` searches the mapping run, boards and all, for the views its SFA
// learns from; without those negatives the demo garden's window model fired on its board
// (precision on the mapping run 95.3 %, against 99.4 % before boards were hidden) and the
// fused error rose from 0.41 to 0.51 m. With them: 0.37-0.41 m. The map then cuts its views with the
// boards hidden as well (landmarks/views.h), placed from its detections.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <vector>

#include <opencv2/core.hpp>

#include "anchors/anchors_csv.h"
#include "core/option_fields.h"
#include "core/recording.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"

namespace slowmark {

struct AnchorBoardOptions {
  bool hide = true;      // hide the boards in training frames (false: train on the frames as recorded)
  bool mine_shown = true;  // odd hard-negative rounds scan the frames with the boards shown (see above)
  double left = 0.72;    // board extent about the tag's centre, tag sides
  double right = 0.72;
  double top = 0.72;
  double bottom = 1.25;
  double feather_px = 1.2;  // Gaussian sigma of the mask's edge, px
  void Check() const;
};

// Every field of AnchorBoardOptions, once, by its name in a model's JSON: f(name, field) for each
// (the detector's model.json; landmarks/detector_io.cpp).
template <typename O, typename F, ForOptions<O, AnchorBoardOptions> = 0>
void VisitFields(O& o, F&& f) {
  f("hide", o.hide);
  f("mine_shown", o.mine_shown);
  f("left", o.left);
  f("right", o.right);
  f("top", o.top);
  f("bottom", o.bottom);
  f("feather_px", o.feather_px);
}

// One board in one frame: its quad (image px, top-left, top-right, bottom-right, bottom-left;
// on a panorama x may lie outside [0, width)) and the side its fill is taken from.
struct AnchorBoard {
  std::array<Eigen::Vector2d, 4> quad;
  int fill_from = 1;  // +1: the texture right of the board; -1: left
};

class AnchorBoards {
 public:
  AnchorBoards() = default;
  // Frames are the recording's frame ids of labels and anchors; anchors may be empty. Labels
  // whose landmark has no spec, and anchors of frames the recording lacks, are skipped.
  AnchorBoards(const Recording& recording, const std::vector<LabelRow>& labels, const std::vector<LandmarkSpec>& specs,
               const std::vector<AnchorRow>& anchors, const AnchorBoardOptions& options);

  bool empty() const { return boards_.empty(); }
  long FrameCount() const { return long(boards_.size()); }
  const std::vector<AnchorBoard>& BoardsAt(size_t index) const;  // by recording index; empty if none
  // Hides the boards of recording frame `index` in `image` (8-bit, 1 or 3 channels, the
  // recording's size), leaving the frame's label boxes as they are.
  void Hide(size_t index, cv::Mat* image) const;

 private:
  AnchorBoardOptions options_;
  bool wrap_ = false;
  std::map<size_t, std::vector<AnchorBoard>> boards_;
  std::map<size_t, std::vector<Box>> keep_;
};

}  // namespace slowmark
