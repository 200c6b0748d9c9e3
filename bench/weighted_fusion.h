// Bench helpers shared by the landmark-SFA ablations (landmark_sfa_tuning, regressor_variants):
// truth positions of frames, and the fusion of per-landmark predictions over a test recording
// through localize/fusion.h (weights 1 / validation median).
#pragma once

#include <map>
#include <vector>

#include "core/recording.h"
#include "localize/fusion.h"
#include "sfa/regression.h"

namespace slowmark::bench {

// The truth (x, y) of each of `frames`, one row each.
inline sfa::RowMatrix TargetsOf(const Recording& rec, const std::vector<long>& frames) {
  std::map<long, const FrameRecord*> by_id;
  for (const auto& f : rec.frames) by_id[f.frame] = &f;
  sfa::RowMatrix t(long(frames.size()), 2);
  for (size_t i = 0; i < frames.size(); ++i) t.row(long(i)) << by_id.at(frames[i])->truth->x, by_id.at(frames[i])->truth->y;
  return t;
}

// The predictions added, fused per frame by localize/fusion.h's FuseWeighted (ICIAP §3.3's
// weighted average with weights 1 / validation median, as the scaling experiment re-fuses).
class WeightedFusion {
 public:
  // One landmark's predictions (rows of (x, y)) for `frames`, weighted 1 / validation_median.
  void Add(const std::vector<long>& frames, const sfa::RowMatrix& xy, double validation_median) {
    const double w = WeightFromValidationError(validation_median);
    const int landmark = landmarks_++;
    for (size_t i = 0; i < frames.size(); ++i)
      by_frame_[frames[i]].emplace_back(landmark, Eigen::Vector2d(xy(long(i), 0), xy(long(i), 1)), w);
  }
  // The frames with a fused estimate, in order (the rows of Errors).
  std::vector<long> Frames() const {
    std::vector<long> frames;
    for (const auto& kv : by_frame_) frames.push_back(kv.first);
    return frames;
  }
  // The fused estimate's Euclidean error against the truth of `test`, one per fused frame.
  Eigen::VectorXd Errors(const Recording& test) const {
    const std::vector<long> frames = Frames();
    const sfa::RowMatrix truth = TargetsOf(test, frames);
    Eigen::VectorXd err(long(frames.size()));
    for (size_t i = 0; i < frames.size(); ++i) {
      const Eigen::Vector2d fused = *FuseWeighted(by_frame_.at(frames[i]));
      err(long(i)) = (fused - Eigen::Vector2d(truth(long(i), 0), truth(long(i), 1))).norm();
    }
    return err;
  }

 private:
  int landmarks_ = 0;
  std::map<long, std::vector<LandmarkEstimate>> by_frame_;  // frame -> the landmarks' estimates
};

}  // namespace slowmark::bench
