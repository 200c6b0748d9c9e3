#include "poses/pose_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include "core/csv.h"
#include "core/error.h"
#include "poses/text_lines.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

using text::FirstDataLine;
using text::ToNumber;
using text::Trim;


// V(w) of SE(2)'s exponential: translation = V(w) v. Series near w = 0.
Eigen::Matrix2d ExpV(double w) {
  double a, b;  // sin(w)/w, (1 - cos(w))/w
  if (std::abs(w) < 1e-6) {
    a = 1 - w * w / 6;
    b = w / 2 - w * w * w / 24;
  } else {
    a = std::sin(w) / w;
    b = (1 - std::cos(w)) / w;
  }
  Eigen::Matrix2d v;
  v << a, -b, b, a;
  return v;
}

Eigen::Matrix2d Rot2(double yaw) {
  Eigen::Matrix2d r;
  r << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return r;
}

Pose2 InterpolateSe2(const Pose2& a, const Pose2& b, double s) {
  const double dyaw = WrapAngle(b.yaw - a.yaw);  // shortest arc
  const Eigen::Vector2d d = Rot2(-a.yaw) * Eigen::Vector2d(b.x - a.x, b.y - a.y);
  const Eigen::Vector2d v = ExpV(dyaw).inverse() * d;  // log's translational part
  const Eigen::Vector2d step = Rot2(a.yaw) * (ExpV(s * dyaw) * (s * v));
  return Pose2{a.x + step.x(), a.y + step.y(), a.yaw + s * dyaw};
}

}  // namespace

std::optional<Pose2> InterpolatePose2(const std::vector<TimedPose2>& samples, double t) {
  if (samples.empty() || !(t >= samples.front().t) || !(t <= samples.back().t))
    return std::nullopt;
  const auto after = std::upper_bound(samples.begin(), samples.end(), t,
                                      [](double v, const TimedPose2& s) { return v < s.t; });
  // samples[i].t <= t < samples[i+1].t, or t is the last sample's time.
  const size_t i = size_t(after - samples.begin()) - 1;
  if (samples[i].t == t || i + 1 == samples.size()) return samples[i].pose;
  const TimedPose2& a = samples[i];
  const TimedPose2& b = samples[i + 1];
  return InterpolateSe2(a.pose, b.pose, (t - a.t) / (b.t - a.t));
}

std::vector<TimedPose2> ReadPoseFile(const fs::path& file, TrajectoryFrame frame,
                                     const Eigen::Matrix3d& robot_from_camera) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) ThrowAt(file.string(), 0, "", "missing or not a file");
  std::vector<TimedPose2> out;
  if (FirstDataLine(file).find(',') == std::string::npos) {
    std::vector<long> lines;
    const std::vector<TumPose> poses = ReadTum(file, &lines);
    for (size_t i = 0; i < poses.size(); ++i) {
      try {
        out.push_back({poses[i].t, GroundPoseFromTum(poses[i], frame, robot_from_camera)});
      } catch (const Error& e) {
        ThrowAt(file.string(), lines[i], "qw",
                std::string(e.what()) + " (are these " + ToString(frame) + " poses?)");
      }
    }
    return out;
  }
  size_t cols[4];
  const CsvReader csv(file, [&cols](const CsvReader& c) {
    const char* names[4] = {"t", "x", "y", "yaw"};
    for (int i = 0; i < 4; ++i) {
      if (c.Column(names[i]) < 0)
        ThrowAt(c.path(), 1, names[i],
                "missing column: a CSV pose file has a header with t,x,y,yaw (s, m, m, rad)");
      cols[i] = size_t(c.Column(names[i]));
    }
  });
  if (csv.rows() == 0) ThrowAt(csv.path(), 2, "t", "no pose rows after the header");
  for (size_t row = 0; row < csv.rows(); ++row) {
    TimedPose2 p;
    p.t = csv.Number(row, cols[0]);
    p.pose = Pose2{csv.Number(row, cols[1]), csv.Number(row, cols[2]), csv.Number(row, cols[3])};
    if (!out.empty() && !(p.t > out.back().t))
      csv.Fail(row, cols[0],
               "time not increasing (" + FormatNumber(p.t) + " s after " +
                   FormatNumber(out.back().t) + " s on line " +
                   std::to_string(csv.line(row - 1)) + ")");
    out.push_back(p);
  }
  return out;
}

std::vector<double> ReadTimestamps(const fs::path& file, std::vector<long>* lines) {
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) ThrowAt(name, 0, "", "missing or not a file");
  std::vector<double> times;
  std::vector<long> where;
  const auto add = [&](double t, long line, const std::function<void(const std::string&)>& fail) {
    if (!times.empty() && !(t > times.back()))
      fail("time not increasing (" + FormatNumber(t) + " s after " + FormatNumber(times.back()) +
           " s on line " + std::to_string(where.back()) + ")");
    times.push_back(t);
    where.push_back(line);
  };
  const std::string first = FirstDataLine(file);
  if (!ToNumber(first)) {  // a CSV with a 't' column
    size_t col = 0;
    const CsvReader csv(file, [&col](const CsvReader& c) { col = c.RequireColumn("t"); });
    for (size_t row = 0; row < csv.rows(); ++row)
      add(csv.Number(row, col), csv.line(row),
          [&](const std::string& m) { csv.Fail(row, col, m); });
  } else {
    std::ifstream in(file);
    long line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      const std::string text = Trim(line);
      if (text.empty() || text[0] == '#') continue;
      const std::optional<double> v = ToNumber(text);
      if (!v) ThrowAt(name, line_no, "t", "not a number ('" + text + "'): one time (s) per line");
      if (std::isnan(*v)) ThrowAt(name, line_no, "t", "NaN is not allowed");
      if (!std::isfinite(*v)) ThrowAt(name, line_no, "t", "must be finite");
      add(*v, line_no, [&](const std::string& m) { ThrowAt(name, line_no, "t", m); });
    }
  }
  if (times.empty()) ThrowAt(name, 1, "t", "no time in the file");
  if (lines) *lines = std::move(where);
  return times;
}

}  // namespace slowmark
