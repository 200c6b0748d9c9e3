// Anchors: objects a pre-trained detector finds reliably, used to bootstrap landmark labels
// (ICIAP 2022 §3.1; docs/design.md §5). slowmark's anchors are AprilTag boards; other detectors
// (e.g. a CNN for bicycles, as in the paper) plug into the same interface.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry.h"

namespace slowmark {

struct AnchorDetection {
  int id = 0;                                  // anchor id (tag id)
  std::array<Eigen::Vector2d, 4> corners;      // image px; for tags the outer black-border corners
  Box box;                                     // bounding box; on a panorama x in [0, width), x + w may exceed width
  double score = 0;                            // detector confidence (AprilTag: decision margin)
};

class AnchorDetector {
 public:
  virtual ~AnchorDetector() = default;
  // Detects anchors in an 8-bit grey or BGR image. `panorama` = true treats the image as a
  // 360-degree equirectangular panorama: anchors crossing the left/right seam are found too.
  // Called once per frame, so a virtual call is fine here.
  virtual std::vector<AnchorDetection> Detect(const cv::Mat& image, bool panorama) const = 0;
};

}  // namespace slowmark
