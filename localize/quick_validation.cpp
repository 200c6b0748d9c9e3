#include "localize/quick_validation.h"

#include <algorithm>

#include "core/error.h"
#include "core/options.h"
#include "landmarks/anchor_boards.h"
#include "landmarks/detections.h"
#include "landmarks/labels.h"
#include "landmarks/views.h"
#include "localize/estimator.h"
#include "localize/pipeline.h"

namespace slowmark {

LandmarkSfaOptions QuickLandmarkOptions() {
  LandmarkSfaOptions o;
  o.top_degrees = {1};
  o.view_normalizations = {ViewNormalization::kNone};
  o.light_jitter = false;
  o.knn.clear();
  return o;
}

void QuickValidationOptions::Check() const {
  landmark.Check();
  split.Check();
  CheckOption(threads >= 0 && threads <= 1024, "QuickValidationOptions", "threads", "must be 0..1024", threads);
}

QuickValidation QuickValidate(const Recording& mapping, const std::vector<AnchorRow>& anchors, const LandmarkSpec& spec,
                              const QuickValidationOptions& options) {
  options.Check();
  const std::vector<LabelRow> labels = GenerateLabels(mapping, anchors, {spec});
  if (long(labels.size()) < options.landmark.min_views)
    throw Error("quick validation of '" + spec.name + "': labelled in " + std::to_string(labels.size()) +
                " mapping frames (at least " + std::to_string(options.landmark.min_views) + " needed)");
  // The view box of the largest label, as the detector's model takes its largest training box.
  ViewBoxSize size{spec.id, spec.name, 0, 0};
  std::vector<DetectionRow> rows;
  for (const LabelRow& l : labels) {
    size.view_w = std::max(size.view_w, l.box.w);
    size.view_h = std::max(size.view_h, l.box.h);
    rows.push_back({l.frame, l.landmark, l.box, 1.0});
  }
  const AnchorBoards boards(mapping, labels, {spec}, anchors, AnchorBoardOptions());
  ViewOptions vo;
  vo.threads = options.threads;
  const std::vector<ViewStream> streams = ExtractViewStreams(mapping, rows, {size}, vo, &boards);
  const ViewStream& stream = streams.front();
  const std::vector<bool> mask = ValidationMask(stream.frames.size(), options.split);
  const RowMatrix targets = TruthPositionsOf(mapping, stream.frames);
  EstimatorReport report;
  TrainLandmarkSfa(stream, targets, mask, options.landmark, &report);
  QuickValidation out;
  out.views = long(stream.views.size());
  out.validation_median_m = report.validation_median;
  out.constant_median_m = ConstantGuessMedian(targets, mask);
  return out;
}

}  // namespace slowmark
