// Test helper: landmark-SFA options small enough to train in about a second: a two-layer network
// on 40 x 40 views, one ridge candidate (6 features, quadratic), no kNN, one top layer (linear)
// and no view normalization, so that exactly one network is trained; at least 20 views.
#pragma once

#include "localize/landmark_sfa.h"

namespace slowmark::testing {

inline void UseSmallNetwork(LandmarkSfaOptions* o) {
  sfa::LayerOptions l1, l2;
  l1.field_size = 8;
  l1.stride = 4;
  l1.node.reduce_dim = l1.node.output_dim = 6;
  l2.field_size = 3;
  l2.stride = 1;
  l2.node.reduce_dim = 8;
  l2.node.output_dim = 6;
  o->network.input_width = o->network.input_height = 40;
  o->network.layers = {l1, l2};
  o->regression.resize(1);
  o->regression[0].num_features = 6;
  o->regression[0].degree = 2;
  o->knn.clear();
  o->top_degrees = {1};
  o->view_normalizations = {ViewNormalization::kNone};
  o->min_views = 20;
}

}  // namespace slowmark::testing
