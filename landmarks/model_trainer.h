// Training one landmark's model (ICIAP 2022 §3.1, "trains a detector to recognize new
// landmarks"; landmarks/detector.h, "Training" and "Calibration"): the row prior fitted to its
// labels, the labelled frames split into training and validation frames, positives (the
// label's window, plus far, oblique and occluded copies) and random negatives, a linear SVM,
// hard_rounds rounds of hard negative mining and retraining, then the threshold calibrated on
// the held-out frames and the validation figures (recall, precision, far recall and score).
// Training frames are seen with the anchors' boards hidden (landmarks/anchor_boards.h).
// Boxes are template boxes (the label grown by the model's context), image px.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "core/geometry.h"
#include "core/recording.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/detector_model.h"

namespace slowmark::detector {

// `model` has its template (cells_w, cells_h), box sizes and context set; the result has its
// weights, bias, row prior, threshold and validation figures too. frames: the labelled frames
// (recording index, template box) to train on and hold out from (every validation_every-th);
// more_held_out: further labelled frames, only for calibrating the threshold. Throws Error
// when fewer than 3 positive windows fit the image.
LandmarkModel TrainLandmarkModel(const Recording& recording, const DetectorOptions& options, LandmarkModel model,
                                 std::vector<std::pair<size_t, Box>> frames,
                                 std::vector<std::pair<size_t, Box>> more_held_out, const AnchorBoards& boards);

}  // namespace slowmark::detector
