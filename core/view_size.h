// The side of a landmark view, px. ICIAP 2022 §3.3 rescales every detected landmark patch to
// 120 × 120 pixels, which is the input of its hierarchical SFA network: the one default of the
// views (landmarks/views.h) and of the network (sfa/hierarchy.h).
#pragma once

namespace slowmark {

inline constexpr int kViewSide = 120;

}  // namespace slowmark
