// Weighted pose particles and their estimate: the machinery shared by the binary prior's
// particle filter (localize/binary/particle_filter.h, ICRA 2010 §III-D) and the temporal filter
// (localize/temporal_filter.h).
//
// PoseParticles holds N poses (x, y in m, yaw in rad, world frame) with weights, normalizes
// them, gives the effective sample size and resamples by the low-variance (systematic) scheme
// of Thrun et al., Probabilistic Robotics, Table 4.4. ModeFinder gives the weighted mode of the
// positions on a grid of `radius` cells (the best 3 × 3 block of cells) and the weighted mean
// and covariance of the particles in it, so that a second hypothesis (a few reset particles far
// away) does not drag the estimate between the two.
// No allocation after construction: the buffers are sized once (Resize) and reused.
#pragma once

#include <cstddef>
#include <vector>

namespace slowmark::binary {

// Effective sample size (Σ w)² / Σ w² (1 / Σ w² for normalized weights).
double EffectiveSampleSize(const std::vector<double>& weights);
// Low-variance resampling (Thrun et al., Probabilistic Robotics, Table 4.4): the indices of
// the particles to keep, `u` in [0, 1) the single random offset. Weights need not be normalized.
void LowVarianceResample(const std::vector<double>& weights, double u, std::vector<int>* chosen);

class PoseParticles {
 public:
  void Resize(size_t n);  // allocates every buffer; weights 1 / n
  size_t size() const { return w.size(); }
  // Scales the weights to sum 1 and returns their sum before; a sum of 0 is left alone.
  double Normalize();
  double EffectiveSampleSize() const { return binary::EffectiveSampleSize(w); }
  // Low-variance resampling with offset u in [0, 1); the weights become 1 / N.
  void Resample(double u);
  void SetUniformWeights();

  std::vector<double> x, y, yaw, w;  // m, m, rad (world frame); weights

 private:
  std::vector<double> nx_, ny_, nyaw_;
  std::vector<int> chosen_;
};

struct ModeCluster {
  double x = 0, y = 0;            // m, weighted mean of the particles in the mode block
  double cxx = 0, cxy = 0, cyy = 0;  // m², their weighted position covariance
  double spread = 0;              // m, their weighted RMS distance to (x, y) = sqrt(cxx + cyy)
  double mass = 0;                // their share of the total weight (weights normalized), 0..1
};

// The weighted mode block of a set of positions (see the header comment). Reusable; one per
// thread. When the positions span more than 4e6 cells the whole set is the "mode".
class ModeFinder {
 public:
  // px, py: n positions (m); w: their weights (normalized: mass is the block's share).
  ModeCluster Find(const double* px, const double* py, const double* w, size_t n, double radius);
  // After Find: whether a position lies in the mode block.
  bool Contains(double px, double py) const;

 private:
  void Bin(double px, double py, long* bx, long* by) const;
  std::vector<double> bins_;
  double min_x_ = 0, min_y_ = 0, radius_ = 1;
  long cols_ = 1, rows_ = 1, best_x_ = 0, best_y_ = 0;
  bool binned_ = false;
};

}  // namespace slowmark::binary
