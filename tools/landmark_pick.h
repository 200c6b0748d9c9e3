// `landmarks define --pick`: the user drags the landmark's box in a window (issue 22, "a good
// landmark is easy to get"). The frame shown is the one where the landmark's tag is detected
// largest; the result is what `--frame F --box x,y,w,h` takes.
#pragma once

#include <string>
#include <vector>

#include "anchors/anchors_csv.h"
#include "core/recording.h"
#include "landmarks/landmark_spec.h"

namespace slowmark::cli {

// The frame (a frame id) where anchor `anchor` has its largest detector box; Error when the
// detector never saw it.
long LargestAnchorFrame(const std::vector<AnchorRow>& anchors, int anchor);

// Shows the frame in an OpenCV window (cv::selectROI, drag then Enter or Space; c cancels) and
// returns the dragged box in image pixels. Throws Error when there is no display (naming the
// --frame/--box command to use instead, `fallback_command`) or when no box was drawn.
Box PickBox(const Recording& recording, long frame, const Box& anchor_box, const std::string& fallback_command);

}  // namespace slowmark::cli
