#include "tools/simgarden/trajectory.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"

namespace slowmark::sim {
namespace {

Vec2 Dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

Vec2 RandomFreePoint(const Scene& scene, double margin, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(scene.extent_min.x(), scene.extent_max.x());
  std::uniform_real_distribution<double> uy(scene.extent_min.y(), scene.extent_max.y());
  for (int i = 0; i < 100000; ++i) {
    const Vec2 p(ux(rng), uy(rng));
    if (scene.IsFree(p, margin)) return p;
  }
  throw Error("scene '" + scene.name + "' has no free space for the robot");
}

// Appends poses that turn in place towards `yaw`, then drive straight to `target`.
void DriveTo(const Vec2& target, const TrajectoryOptions& o, std::vector<Pose2>* poses) {
  Pose2 cur = poses->back();
  const Vec2 delta = target - Vec2(cur.x, cur.y);
  const double dist = delta.norm();
  if (dist < 1e-9) return;
  const double goal = std::atan2(delta.y(), delta.x());
  const double turn_step = o.turn_rate / o.frame_rate;
  double diff = WrapAngle(goal - cur.yaw);
  while (std::abs(diff) > turn_step) {
    cur.yaw = WrapAngle(cur.yaw + (diff > 0 ? turn_step : -turn_step));
    poses->push_back(cur);
    diff = WrapAngle(goal - cur.yaw);
  }
  cur.yaw = goal;
  const double step = o.speed / o.frame_rate;
  const int n = std::max(1, int(std::ceil(dist / step - 1e-9)));
  const Vec2 start(cur.x, cur.y);
  for (int k = 1; k <= n; ++k) {
    const Vec2 p = start + delta * (double(k) / n);
    cur.x = p.x();
    cur.y = p.y();
    poses->push_back(cur);
  }
}

std::vector<Pose2> RandomBounce(const Scene& scene, const TrajectoryOptions& o, int frames,
                                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0, 1);
  const Vec2 start = RandomFreePoint(scene, o.robot_radius, rng);
  Pose2 cur{start.x(), start.y(), (uni(rng) * 2 - 1) * kPi};
  std::vector<Pose2> poses{cur};
  const double step = o.speed / o.frame_rate, turn_step = o.turn_rate / o.frame_rate;
  double turn_left = 0;  // rad still to turn in place
  int stuck = 0;
  while (int(poses.size()) < frames) {
    if (std::abs(turn_left) > 1e-9) {
      const double t = std::clamp(turn_left, -turn_step, turn_step);
      cur.yaw = WrapAngle(cur.yaw + t);
      turn_left -= t;
    } else {
      const Vec2 next = Vec2(cur.x, cur.y) + step * Dir(cur.yaw);
      if (scene.IsFree(next, o.robot_radius)) {
        cur.x = next.x();
        cur.y = next.y();
        stuck = 0;
      } else {
        // Bounce: a random new heading between 100 and 260 degrees away, either way round.
        const double a = (100 + 160 * uni(rng)) * kPi / 180;
        turn_left = (uni(rng) < 0.5 ? a : -a);
        if (++stuck > 50) throw Error("random trajectory got stuck in scene '" + scene.name + "'");
        continue;
      }
    }
    poses.push_back(cur);
  }
  return poses;
}

std::vector<Pose2> Infield(const Scene& scene, const TrajectoryOptions& o, int frames,
                           std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0, 1);
  const Vec2 start = RandomFreePoint(scene, o.robot_radius, rng);
  Pose2 cur{start.x(), start.y(), gauss(rng)};
  std::vector<Pose2> poses{cur};
  const double step = o.speed / o.frame_rate, turn_step = o.turn_rate / o.frame_rate;
  double curvature = 0;  // rad per step, a slowly varying random process
  int side = 1;
  while (int(poses.size()) < frames) {
    curvature = 0.95 * curvature + 0.012 * gauss(rng);
    const double yaw = WrapAngle(cur.yaw + curvature);
    const Vec2 next = Vec2(cur.x, cur.y) + step * Dir(yaw);
    if (scene.IsFree(next, o.robot_radius)) {
      cur = {next.x(), next.y(), yaw};
      if (gauss(rng) > 2.0) side = -side;
    } else {
      cur.yaw = WrapAngle(cur.yaw + side * turn_step);  // turn away slowly until free
    }
    poses.push_back(cur);
  }
  return poses;
}

// Occupancy of the free space on a 5 cm grid; returns the outer contour in world metres.
std::vector<Vec2> FreeSpaceContour(const Scene& scene, double margin) {
  const double cell = 0.05;
  const Vec2 lo = scene.extent_min;
  const int w = int((scene.extent_max.x() - lo.x()) / cell), h = int((scene.extent_max.y() - lo.y()) / cell);
  cv::Mat free(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (scene.IsFree(lo + Vec2((x + 0.5) * cell, (y + 0.5) * cell), margin)) free.at<uchar>(y, x) = 255;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(free, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) throw Error("scene '" + scene.name + "' has no free space for the robot");
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  std::vector<cv::Point> simple;
  cv::approxPolyDP(*largest, simple, 1.5, true);
  std::vector<Vec2> out;
  for (const cv::Point& p : simple) out.push_back(lo + Vec2((p.x + 0.5) * cell, (p.y + 0.5) * cell));
  // Counter-clockwise in world coordinates.
  double area = 0;
  for (size_t i = 0, j = out.size() - 1; i < out.size(); j = i++)
    area += out[j].x() * out[i].y() - out[i].x() * out[j].y();
  if (area < 0) std::reverse(out.begin(), out.end());
  return out;
}

std::vector<Pose2> Border(const Scene& scene, const TrajectoryOptions& o, int frames) {
  const std::vector<Vec2> contour = FreeSpaceContour(scene, o.robot_radius + 0.1);
  // Start at the contour vertex nearest the lawn's first corner.
  size_t start = 0;
  for (size_t i = 0; i < contour.size(); ++i)
    if ((contour[i] - scene.lawn[0]).norm() < (contour[start] - scene.lawn[0]).norm()) start = i;
  const Vec2 p0 = contour[start], p1 = contour[(start + 1) % contour.size()];
  std::vector<Pose2> poses{{p0.x(), p0.y(), std::atan2(p1.y() - p0.y(), p1.x() - p0.x())}};
  for (size_t k = 1; int(poses.size()) < frames; ++k) DriveTo(contour[(start + k) % contour.size()], o, &poses);
  return poses;
}

std::vector<Pose2> Grid(const Scene& scene, const TrajectoryOptions& o, int frames,
                        std::mt19937_64& rng) {
  std::uniform_real_distribution<double> heading(-kPi, kPi);
  std::vector<Pose2> poses;
  const double s = o.grid_spacing;
  double min_x = 1e30, min_y = 1e30, max_x = -1e30, max_y = -1e30;
  for (const Vec2& p : scene.lawn) {
    min_x = std::min(min_x, p.x()); max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()); max_y = std::max(max_y, p.y());
  }
  int row = 0;
  for (double y = min_y + 0.5 * s; y < max_y; y += s, ++row) {
    std::vector<Pose2> line;
    for (double x = min_x + 0.5 * s; x < max_x; x += s)
      if (scene.IsFree({x, y}, 0.05, /*allow_low=*/true)) line.push_back({x, y, heading(rng)});
    if (row % 2) std::reverse(line.begin(), line.end());
    poses.insert(poses.end(), line.begin(), line.end());
  }
  if (frames > 0 && frames < int(poses.size())) {  // an evenly spread subset
    std::vector<Pose2> subset;
    for (int i = 0; i < frames; ++i) subset.push_back(poses[size_t(double(i) * poses.size() / frames)]);
    poses = subset;
  }
  return poses;
}

// Shortest 8-connected path through free 10 cm cells (breadth-first on a precomputed mask),
// returned as waypoints with straight runs merged. Used to move between mowing lanes.
class FreeSpacePlanner {
 public:
  FreeSpacePlanner(const Scene& scene, double margin) : lo_(scene.extent_min) {
    w_ = int((scene.extent_max.x() - lo_.x()) / kCell);
    h_ = int((scene.extent_max.y() - lo_.y()) / kCell);
    free_.assign(size_t(w_) * h_, 0);
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) free_[size_t(y) * w_ + x] = scene.IsFree(Center(x, y), margin);
  }

  std::vector<Vec2> Path(const Vec2& a, const Vec2& b) const {
    const int start = Index(a), goal = Index(b);
    if (start < 0 || goal < 0 || start == goal || !free_[start] || !free_[goal]) return {b};
    std::vector<int> parent(free_.size(), -1);
    std::vector<int> queue{start};
    parent[start] = start;
    for (size_t q = 0; q < queue.size() && parent[goal] < 0; ++q) {
      const int c = queue[q], cx = c % w_, cy = c / w_;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
          const int n = ny * w_ + nx;
          if (!free_[n] || parent[n] >= 0) continue;
          parent[n] = c;
          queue.push_back(n);
        }
    }
    if (parent[goal] < 0) return {b};
    std::vector<int> cells;
    for (int c = goal; c != start; c = parent[c]) cells.push_back(c);
    std::reverse(cells.begin(), cells.end());
    std::vector<Vec2> out;
    for (size_t i = 0; i < cells.size(); ++i) {
      const bool turn = i + 1 == cells.size() || cells[i + 1] - cells[i] != cells[i] - (i ? cells[i - 1] : start);
      if (turn) out.push_back(Center(cells[i] % w_, cells[i] / w_));
    }
    out.back() = b;
    return out;
  }

 private:
  static constexpr double kCell = 0.1;
  Vec2 Center(int x, int y) const { return lo_ + Vec2((x + 0.5) * kCell, (y + 0.5) * kCell); }
  int Index(const Vec2& p) const {
    const int x = int((p.x() - lo_.x()) / kCell), y = int((p.y() - lo_.y()) / kCell);
    return (x < 0 || y < 0 || x >= w_ || y >= h_) ? -1 : y * w_ + x;
  }
  Vec2 lo_;
  int w_ = 0, h_ = 0;
  std::vector<char> free_;
};

std::vector<Pose2> Stripes(const Scene& scene, const TrajectoryOptions& o, int frames) {
  const double lane = 0.5, sample = 0.05;
  double min_x = 1e30, min_y = 1e30, max_x = -1e30, max_y = -1e30;
  for (const Vec2& p : scene.lawn) {
    min_x = std::min(min_x, p.x()); max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()); max_y = std::max(max_y, p.y());
  }
  // Free intervals along each lane, visited in alternating directions.
  std::vector<std::pair<Vec2, Vec2>> pieces;
  int k = 0;
  for (double y = min_y + 0.5 * lane; y < max_y; y += lane, ++k) {
    std::vector<std::pair<Vec2, Vec2>> lane_pieces;
    bool in = false;
    Vec2 a;
    for (double x = min_x; x <= max_x + sample; x += sample) {
      const bool f = x <= max_x && scene.IsFree({x, y}, o.robot_radius);
      if (f && !in) a = Vec2(x, y);
      if (!f && in && x - sample - a.x() > 0.3) lane_pieces.push_back({a, Vec2(x - sample, y)});
      in = f;
    }
    if (k % 2) {
      std::reverse(lane_pieces.begin(), lane_pieces.end());
      for (auto& p : lane_pieces) std::swap(p.first, p.second);
    }
    pieces.insert(pieces.end(), lane_pieces.begin(), lane_pieces.end());
  }
  if (pieces.empty()) throw Error("scene '" + scene.name + "' has no lanes to mow");
  const FreeSpacePlanner planner(scene, o.robot_radius);
  std::vector<Pose2> poses{{pieces[0].first.x(), pieces[0].first.y(), 0}};
  for (size_t i = 0; int(poses.size()) < frames; ++i) {
    const auto& piece = pieces[i % pieces.size()];
    for (const Vec2& w : planner.Path({poses.back().x, poses.back().y}, piece.first)) DriveTo(w, o, &poses);
    DriveTo(piece.second, o, &poses);
  }
  return poses;
}
}  // namespace

const std::vector<std::string>& TrajectoryNames() {
  static const std::vector<std::string> names = {"random", "border", "infield", "grid", "stripes"};
  return names;
}

void TrajectoryOptions::Check() const {
  const auto& names = TrajectoryNames();
  CheckOption(std::find(names.begin(), names.end(), kind) != names.end(), "TrajectoryOptions", "kind",
              "must be random, border, infield, grid or stripes", kind);
  // The poses are made up front (24 bytes each): the frame cap bounds that memory.
  CheckOption(frames >= 0 && frames <= kMaxFrames, "TrajectoryOptions", "frames", "must be 0..1000000 (0 = default)",
              frames);
  CheckOption(frame_rate > 0 && frame_rate <= 1000, "TrajectoryOptions", "frame_rate",
              "must be finite, in (0, 1000] Hz", frame_rate);
  CheckOption(speed > 0 && speed <= 100, "TrajectoryOptions", "speed", "must be in (0, 100] m/s", speed);
  CheckOption(turn_rate > 0 && turn_rate <= 100, "TrajectoryOptions", "turn_rate", "must be in (0, 100] rad/s",
              turn_rate);
  CheckOption(grid_spacing >= 0.01 && grid_spacing <= 100, "TrajectoryOptions", "grid_spacing",
              "must be in [0.01, 100] m", grid_spacing);
  CheckOption(robot_radius >= 0 && robot_radius <= 10, "TrajectoryOptions", "robot_radius", "must be 0..10 m",
              robot_radius);
}

std::vector<Pose2> MakeTrajectory(const Scene& scene, const TrajectoryOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.random_seed * 0xD1B54A32D192ED03ull + 3);
  const int frames = o.frames > 0 ? o.frames : 1500;
  std::vector<Pose2> poses;
  if (o.kind == "random") poses = RandomBounce(scene, o, frames, rng);
  if (o.kind == "infield") poses = Infield(scene, o, frames, rng);
  if (o.kind == "border") poses = Border(scene, o, frames);
  if (o.kind == "grid") return Grid(scene, o, o.frames, rng);
  if (o.kind == "stripes") poses = Stripes(scene, o, frames);
  poses.resize(std::min(poses.size(), size_t(frames)));
  return poses;
}

void OdometryOptions::Check() const {
  CheckOption(distance_noise >= 0, "OdometryOptions", "distance_noise", "must be >= 0", distance_noise);
  CheckOption(yaw_noise >= 0, "OdometryOptions", "yaw_noise", "must be >= 0", yaw_noise);
}

std::vector<Pose2> MakeOdometry(const std::vector<Pose2>& truth, const OdometryOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.random_seed * 0x2545F4914F6CDD1Dull + 5);
  std::normal_distribution<double> gauss(0, 1);
  const double scale = 1.0 + (gauss(rng) > 0 ? o.scale_error : -o.scale_error);
  const double drift = (gauss(rng) > 0 ? o.yaw_drift : -o.yaw_drift);
  std::vector<Pose2> odom;
  if (truth.empty()) return odom;
  odom.push_back(truth[0]);
  for (size_t k = 1; k < truth.size(); ++k) {
    const Pose2& a = truth[k - 1];
    const Pose2& b = truth[k];
    // The true motion in the robot frame of `a`: forward distance and heading change.
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double forward = std::cos(a.yaw) * dx + std::sin(a.yaw) * dy;
    const double lateral = -std::sin(a.yaw) * dx + std::cos(a.yaw) * dy;
    const double dyaw = WrapAngle(b.yaw - a.yaw);
    const double dist = std::hypot(forward, lateral);
    const double f = forward * scale + o.distance_noise * std::sqrt(dist) * gauss(rng);
    const double l = lateral * scale;
    const bool moved = dist > 1e-9 || std::abs(dyaw) > 1e-9;
    const double dy_odom = dyaw + (moved ? o.yaw_noise * gauss(rng) : 0.0) + drift * dist;
    const Pose2& p = odom.back();
    Pose2 n;
    n.x = p.x + std::cos(p.yaw) * f - std::sin(p.yaw) * l;
    n.y = p.y + std::sin(p.yaw) * f + std::cos(p.yaw) * l;
    n.yaw = WrapAngle(p.yaw + dy_odom);
    odom.push_back(n);
  }
  return odom;
}

}  // namespace slowmark::sim
