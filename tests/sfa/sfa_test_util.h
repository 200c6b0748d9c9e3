// Shared helpers of the sfa tests: CSV matrices, correlations, temporary folders and the
// synthetic view generator (a textured wall seen by a camera moving over a 2D area).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/csv.h"
#include "sfa/linear_sfa.h"

namespace slowmark::sfa::test {

inline std::filesystem::path DataDir() { return std::filesystem::path(SLOWMARK_SOURCE_DIR) / "tests/sfa/data"; }

// Reads a numeric CSV; with a 'sequence' column, rows are split into sequences at its changes.
inline std::vector<RowMatrix> ReadSequences(const std::filesystem::path& file) {
  const CsvReader csv(file);
  const int seq_col = csv.Column("sequence");
  std::vector<size_t> cols;
  for (size_t c = 0; c < csv.header().size(); ++c)
    if (int(c) != seq_col) cols.push_back(c);
  std::vector<RowMatrix> sequences;
  std::vector<std::vector<double>> rows;
  auto flush = [&]() {
    if (rows.empty()) return;
    RowMatrix m(long(rows.size()), long(cols.size()));
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < cols.size(); ++c) m(long(r), long(c)) = rows[r][c];
    sequences.push_back(m);
    rows.clear();
  };
  for (size_t r = 0; r < csv.rows(); ++r) {
    if (seq_col >= 0 && r > 0 && csv.Field(r, size_t(seq_col)) != csv.Field(r - 1, size_t(seq_col))) flush();
    std::vector<double> row;
    for (size_t c : cols) row.push_back(csv.Number(r, c));
    rows.push_back(row);
  }
  flush();
  return sequences;
}

inline RowMatrix Stack(const std::vector<RowMatrix>& parts) {
  long n = 0;
  for (const auto& p : parts) n += long(p.rows());
  RowMatrix out(n, parts.front().cols());
  long at = 0;
  for (const auto& p : parts) {
    out.middleRows(at, p.rows()) = p;
    at += long(p.rows());
  }
  return out;
}

inline double Correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd ca = a.array() - a.mean(), cb = b.array() - b.mean();
  return ca.dot(cb) / (ca.norm() * cb.norm());
}

// Sample covariance with the (T − 1) normalization SFA uses.
inline Eigen::MatrixXd SampleCovariance(const RowMatrix& y) {
  const RowMatrix c = y.rowwise() - y.colwise().mean();
  return (c.transpose() * c) / double(y.rows() - 1);
}

// A fresh empty folder under the system temp dir, removed at destruction.
class TempFolder {
 public:
  explicit TempFolder(const std::string& name) {
    path_ = std::filesystem::temp_directory_path() /
            ("slowmark_sfa_test_" + name + "_" + std::to_string(std::random_device{}()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// --- synthetic views -------------------------------------------------------------------------
// A pinhole camera at (x, y) looks straight at a vertical wall (the plane Y = 0) from distance
// y; the wall carries a smooth random texture (a sum of sinusoids). Moving sideways shifts the
// view, moving away shrinks it: a miniature of landmark views taken from different positions.
struct WallViewOptions {
  int size = 40;              // view side, pixels
  double focal = 40.0;        // focal length, pixels
  double x_min = -1.0, x_max = 1.0;  // lateral range of the camera, metres
  double y_min = 2.0, y_max = 4.0;   // distance range from the wall, metres
  double step = 0.03;         // mean distance per frame, metres
  int waves = 24;             // sinusoids in the texture
  unsigned random_seed = 7;   // texture and trajectory
};

struct WallSequence {
  std::vector<cv::Mat> views;  // CV_8UC1
  RowMatrix positions;         // frames × 2: (x, y) in metres
};

class WallScene {
 public:
  explicit WallScene(const WallViewOptions& options) : options_(options) {
    std::mt19937 rng(options.random_seed);
    std::uniform_real_distribution<double> angle(0, 2 * M_PI), freq(0.6, 2.2), phase(0, 2 * M_PI);
    for (int i = 0; i < options.waves; ++i) {
      const double a = angle(rng), f = freq(rng);
      waves_.push_back({f * std::cos(a), f * std::sin(a), phase(rng)});
    }
  }

  cv::Mat Render(double x, double y) const {
    const int n = options_.size;
    cv::Mat view(n, n, CV_8UC1);
    const double c = (n - 1) / 2.0;
    for (int v = 0; v < n; ++v) {
      for (int u = 0; u < n; ++u) {
        const double wx = x + (u - c) * y / options_.focal, wz = 1.0 - (v - c) * y / options_.focal;
        double value = 0;
        for (const auto& w : waves_) value += std::sin(2 * M_PI * (w[0] * wx + w[1] * wz) + w[2]);
        value = 128.0 + 100.0 * value / std::sqrt(double(waves_.size()) / 2.0) / 2.5;
        view.at<uchar>(v, u) = cv::saturate_cast<uchar>(value);
      }
    }
    return view;
  }

  // A smooth random walk reflected at the borders of the area.
  WallSequence Walk(int frames, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> turn(0.0, 0.35);
    std::uniform_real_distribution<double> uniform(0, 1);
    double x = options_.x_min + uniform(rng) * (options_.x_max - options_.x_min);
    double y = options_.y_min + uniform(rng) * (options_.y_max - options_.y_min);
    double heading = uniform(rng) * 2 * M_PI;
    WallSequence out;
    out.positions.resize(frames, 2);
    for (int i = 0; i < frames; ++i) {
      out.views.push_back(Render(x, y));
      out.positions(i, 0) = x;
      out.positions(i, 1) = y;
      heading += turn(rng);
      x += options_.step * std::cos(heading);
      y += options_.step * std::sin(heading);
      if (x < options_.x_min || x > options_.x_max) {
        heading = M_PI - heading;
        x = std::clamp(x, options_.x_min, options_.x_max);
      }
      if (y < options_.y_min || y > options_.y_max) {
        heading = -heading;
        y = std::clamp(y, options_.y_min, options_.y_max);
      }
    }
    return out;
  }

 private:
  WallViewOptions options_;
  std::vector<std::array<double, 3>> waves_;
};

}  // namespace slowmark::sfa::test
