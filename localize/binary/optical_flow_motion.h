// The binary motion measurement (ICRA 2010 §III-A): is the robot moving (1) or not (0)?
// Dense optical flow (Farnebäck, cv::calcOpticalFlowFarneback) between consecutive frames,
// resized to width × height grey; the robot is moving when the median flow length exceeds
// `threshold` pixels. On a 360° panorama a turn in place shifts every column alike, so with
// remove_rotation the median horizontal flow is subtracted first: turning in place then counts
// as "not moving" (no change of position), which is what the filter's motion update needs.
// Used when a recording has no odometry.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

namespace slowmark::binary {

struct OpticalFlowMotionOptions {
  int width = 240;              // px, frames are resized to width × height before the flow
  int height = 40;              // px
  double threshold = 0.25;      // px at `width`, median flow length above which "moving"
  bool remove_rotation = true;  // subtract the median horizontal flow (yaw on a panorama)
  int levels = 3;               // Farnebäck pyramid levels
  int window = 9;               // px, Farnebäck averaging window (max 255)
  void Check() const;
};

// Median flow length (px at options.width) between two 8-bit frames.
double MedianFlowLength(const cv::Mat& previous, const cv::Mat& current,
                        const OpticalFlowMotionOptions& options);

class OpticalFlowMotion {
 public:
  explicit OpticalFlowMotion(const OpticalFlowMotionOptions& options = {});
  // The motion bit for this frame against the previous one (nullopt for the first frame).
  std::optional<bool> Update(const cv::Mat& frame);
  double last_median_flow() const { return last_median_; }  // px, −1 before the second frame

 private:
  OpticalFlowMotionOptions options_;
  cv::Mat previous_;
  double last_median_ = -1;
};

}  // namespace slowmark::binary
