// A quick SFA validation of a landmark region before a detector exists (issue 22, "A good
// landmark is easy to get": `landmarks define --auto` ranks its ok candidates by it).
//
// The region's views are cut at its labels (landmarks/labels.h: every mapping frame where its
// anchor is known and the region lies in the image), with the anchor boards hidden as the
// detector's training hides them, at the view box of the largest label (as LandmarkModel's
// view box). One SFA network learns them (QuickLandmarkOptions: the default network with a
// linear top layer, raw views, no light jitter, no kNN; the ridge candidates of
// LandmarkSfaOptions), and its regressor's held-out median (the held-out blocks of the mapping
// run, localize/sequences.h) is compared with always answering the mean position, as `map`
// judges a landmark (MapOptions::max_weak_ratio). A region whose views do not tell places
// apart gets a ratio near 1; a distinctive object seen from many places, a small one.
// Cost: one network on the region's views (about 10 s for 1,000 views on 2 cores).
#pragma once

#include <vector>

#include "core/recording.h"
#include "anchors/anchors_csv.h"
#include "landmarks/landmark_spec.h"
#include "localize/landmark_sfa.h"
#include "localize/sequences.h"

namespace slowmark {

// LandmarkSfaOptions for the quick validation (see the header comment).
LandmarkSfaOptions QuickLandmarkOptions();

struct QuickValidationOptions {
  LandmarkSfaOptions landmark = QuickLandmarkOptions();
  SplitOptions split;
  int threads = 0;  // view extraction (0 = all hardware threads); max 1024
  void Check() const;
};

struct QuickValidation {
  long views = 0;                  // labelled mapping frames
  double validation_median_m = 0;  // the network's held-out median error, m
  double constant_median_m = 0;    // held-out median of always answering the training views' mean, m
  // validation / constant (0 when the constant guess is 0): lower is better; map calls a
  // landmark weak above 0.5.
  double Ratio() const { return constant_median_m > 0 ? validation_median_m / constant_median_m : 0; }
};

// Throws Error when the region has fewer than options.landmark.min_views labels, or when the
// recording has no truth poses.
QuickValidation QuickValidate(const Recording& mapping, const std::vector<AnchorRow>& anchors, const LandmarkSpec& spec,
                              const QuickValidationOptions& options);

}  // namespace slowmark
