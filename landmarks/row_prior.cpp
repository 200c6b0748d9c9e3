#include "landmarks/row_prior.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace slowmark::detector {

RowPrior FitRowPrior(const std::vector<Box>& boxes, double min_tolerance) {
  std::vector<std::pair<double, double>> pts;
  for (const Box& box : boxes) pts.push_back({box.h, box.CenterY()});
  RowPrior p;
  auto fit = [&](const std::vector<std::pair<double, double>>& v) {
    double mx = 0, my = 0;
    for (const auto& [h, c] : v) mx += h, my += c;
    mx /= double(v.size());
    my /= double(v.size());
    double sxx = 0, sxy = 0;
    for (const auto& [h, c] : v) sxx += (h - mx) * (h - mx), sxy += (h - mx) * (c - my);
    p.b = sxx > 1e-6 * double(v.size()) ? sxy / sxx : 0.0;
    p.a = my - p.b * mx;
  };
  auto sigma = [&](const std::vector<std::pair<double, double>>& v) {
    std::vector<double> r;
    for (const auto& [h, c] : v) r.push_back(std::abs(c - p.a - p.b * h));
    std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
    return 1.4826 * r[r.size() / 2];
  };
  fit(pts);
  const double s0 = std::max(1.0, sigma(pts));
  std::vector<std::pair<double, double>> inliers;
  for (const auto& q : pts)
    if (std::abs(q.second - p.a - p.b * q.first) <= 3 * s0) inliers.push_back(q);
  if (inliers.size() >= 3) fit(inliers);
  p.tolerance = std::max(min_tolerance, 3 * sigma(inliers.size() >= 3 ? inliers : pts));
  return p;
}

// Whether a landmark's lower edge lies below the camera's height (the row prior's horizon row
// a), from the prior of its boxes grown by `context`: the label's bottom row a + (b +
// 1/(2·context))·h grows with the box height h. A low camera sees over furniture, bushes and
// low walls to what lies above it; what reaches below it (a door, a gate) gets partly hidden
// (occluded positives), and what lies wholly above it is seen against its own wall or roof

bool LabelReachesBelowCamera(double prior_b, double context) { return prior_b + 0.5 / context > 0; }

}  // namespace slowmark::detector
