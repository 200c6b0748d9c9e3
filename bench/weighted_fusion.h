// Bench helpers shared by the landmark-SFA ablations (landmark_sfa_tuning, regressor_variants):
// truth positions of frames, and the pipeline's fusion (weights 1 / validation median) of
// per-landmark predictions over a test recording.
#pragma once

#include <algorithm>
#include <map>
#include <vector>

#include "core/recording.h"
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

// Weighted average per frame of the predictions added, as `slowmark localize` fuses.
class WeightedFusion {
 public:
  // One landmark's predictions (rows of (x, y)) for `frames`, weighted 1 / validation_median.
  void Add(const std::vector<long>& frames, const sfa::RowMatrix& xy, double validation_median) {
    const double w = 1.0 / std::max(validation_median, 1e-3);
    for (size_t i = 0; i < frames.size(); ++i) {
      auto& f = fused_.try_emplace(frames[i], Eigen::Vector2d::Zero(), 0.0).first->second;
      f.first += w * Eigen::Vector2d(xy(long(i), 0), xy(long(i), 1));
      f.second += w;
    }
  }
  // The fused estimate's Euclidean error against the truth of `test`, one per fused frame.
  Eigen::VectorXd Errors(const Recording& test) const {
    std::vector<long> frames;
    for (const auto& kv : fused_) frames.push_back(kv.first);
    const sfa::RowMatrix truth = TargetsOf(test, frames);
    Eigen::VectorXd err(long(frames.size()));
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto& f = fused_.at(frames[i]);
      err(long(i)) = (f.first / f.second - Eigen::Vector2d(truth(long(i), 0), truth(long(i), 1))).norm();
    }
    return err;
  }

 private:
  std::map<long, std::pair<Eigen::Vector2d, double>> fused_;  // frame -> (weighted sum, weight sum)
};

}  // namespace slowmark::bench
