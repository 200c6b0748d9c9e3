#include "poses/tum.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

const char* const kFields[8] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};

std::vector<std::string> SplitWhitespace(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string token; in >> token;) out.push_back(token);
  return out;
}

double ParseNumber(const std::string& text, const std::string& file, long line,
                   const std::string& field) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0')
    ThrowAt(file, line, field, "not a number ('" + text + "')");
  if (std::isnan(v)) ThrowAt(file, line, field, "NaN is not allowed");
  if (!std::isfinite(v) || errno == ERANGE)
    ThrowAt(file, line, field, "must be finite ('" + text + "')");
  return v;
}

TumPose ParseRow(const std::vector<std::string>& tokens, const std::string& file, long line) {
  if (tokens.size() < 8)
    ThrowAt(file, line, kFields[tokens.size()],
            "missing field: a TUM row is 't x y z qx qy qz qw' (8 fields), got " +
                std::to_string(tokens.size()));
  if (tokens.size() > 8)
    ThrowAt(file, line, "column " + std::to_string(9),
            "extra field: a TUM row is 't x y z qx qy qz qw' (8 fields), got " +
                std::to_string(tokens.size()));
  double v[8];
  for (int i = 0; i < 8; ++i) v[i] = ParseNumber(tokens[size_t(i)], file, line, kFields[i]);
  TumPose p;
  p.t = v[0];
  p.position = Eigen::Vector3d(v[1], v[2], v[3]);
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen's constructor is (w, x, y, z)
  const double norm = q.norm();
  if (std::abs(norm - 1) > kTumQuaternionTolerance)
    ThrowAt(file, line, "qw",
            "quaternion (qx qy qz qw) is not a unit quaternion: its norm is " +
                FormatNumber(norm) + " (tolerance " + FormatNumber(kTumQuaternionTolerance) +
                ")");
  if (std::abs(norm - 1) > 1e-12) q.normalize();
  p.orientation = q;
  return p;
}

bool Finite(const TumPose& p) {
  return std::isfinite(p.t) && p.position.allFinite() && p.orientation.coeffs().allFinite();
}

double Heading(const Eigen::Vector3d& axis) { return std::atan2(axis.y(), axis.x()); }

}  // namespace

std::vector<TumPose> ReadTum(const fs::path& file, std::vector<long>* lines) {
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) ThrowAt(name, 0, "", "missing or not a file");
  std::istringstream in(ReadFile(file));
  std::vector<TumPose> poses;
  std::vector<long> pose_lines;
  long line_no = 0, previous_line = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = line.substr(3);
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    TumPose p = ParseRow(SplitWhitespace(line), name, line_no);
    if (!poses.empty() && !(p.t > poses.back().t))
      ThrowAt(name, line_no, "t",
              "time not increasing (" + FormatNumber(p.t) + " s after " +
                  FormatNumber(poses.back().t) + " s on line " + std::to_string(previous_line) +
                  ")");
    poses.push_back(p);
    pose_lines.push_back(line_no);
    previous_line = line_no;
  }
  if (poses.empty())
    ThrowAt(name, line_no + 1, "t", "no pose: the file is empty (or only comments)");
  if (lines) *lines = std::move(pose_lines);
  return poses;
}

std::string TumText(const std::vector<TumPose>& poses, const std::string& comment) {
  std::string text = "# t x y z qx qy qz qw (TUM: s, m, world_from_body quaternion)\n";
  if (!comment.empty()) text += "# " + comment + "\n";
  for (const TumPose& p : poses) {
    const Eigen::Quaterniond& q = p.orientation;
    const double v[8] = {p.t, p.position.x(), p.position.y(), p.position.z(),
                         q.x(), q.y(), q.z(), q.w()};
    for (int i = 0; i < 8; ++i) {
      if (i) text += ' ';
      text += FormatNumber(v[i]);
    }
    text += '\n';
  }
  return text;
}

void WriteTum(const fs::path& file, const std::vector<TumPose>& poses,
              const std::string& comment) {
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!Finite(poses[i]))
      throw Error("WriteTum: " + file.string() + ": pose " + std::to_string(i) +
                  " is not finite");
    if (i > 0 && !(poses[i].t > poses[i - 1].t))
      throw Error("WriteTum: " + file.string() + ": pose " + std::to_string(i) +
                  ": time not increasing (" + FormatNumber(poses[i].t) + " s after " +
                  FormatNumber(poses[i - 1].t) + " s)");
  }
  if (comment.find_first_of("\r\n") != std::string::npos)
    throw Error("WriteTum: the comment must be one line");
  WriteFileAtomic(file, TumText(poses, comment));
}

std::string ToString(TrajectoryFrame frame) {
  return frame == TrajectoryFrame::kBody ? "body" : "camera";
}

TrajectoryFrame TrajectoryFrameFromString(const std::string& name) {
  if (name == "body") return TrajectoryFrame::kBody;
  if (name == "camera") return TrajectoryFrame::kCamera;
  throw UsageError("unknown trajectory frame '" + name + "' (expected body or camera)");
}

Pose2 GroundPoseFromTum(const TumPose& pose, TrajectoryFrame frame,
                        const Eigen::Matrix3d& robot_from_camera) {
  constexpr double kMinHorizontal = 0.3;  // |projected axis| below this: no usable azimuth
  const Eigen::Matrix3d world_from_pose = pose.orientation.toRotationMatrix();
  Pose2 out{pose.position.x(), pose.position.y(), 0};
  if (frame == TrajectoryFrame::kBody) {
    const Eigen::Vector3d forward = world_from_pose.col(0);
    if (forward.head<2>().norm() < 1e-9)
      throw Error("TUM pose at t = " + FormatNumber(pose.t) +
                  " s: the body's x axis is vertical, so it has no heading");
    out.yaw = Heading(forward);
    return out;
  }
  const Eigen::Vector3d forward_in_robot = robot_from_camera.col(2);
  if (forward_in_robot.head<2>().norm() >= kMinHorizontal) {
    const Eigen::Vector3d forward_in_world = world_from_pose.col(2);
    if (forward_in_world.head<2>().norm() < 1e-9)
      throw Error("TUM pose at t = " + FormatNumber(pose.t) +
                  " s: the camera looks straight up or down, so it has no heading");
    out.yaw = WrapAngle(Heading(forward_in_world) - Heading(forward_in_robot));
    return out;
  }
  const Eigen::Vector3d robot_x = world_from_pose * robot_from_camera.transpose().col(0);
  if (robot_x.head<2>().norm() < 1e-9)
    throw Error("TUM pose at t = " + FormatNumber(pose.t) +
                " s: the robot's x axis is vertical, so it has no heading");
  out.yaw = Heading(robot_x);
  return out;
}

TumPose TumFromGroundPose(double t, const Pose2& robot_in_world, TrajectoryFrame frame,
                          const Eigen::Matrix3d& robot_from_camera, double camera_height) {
  TumPose p;
  p.t = t;
  const Eigen::Matrix3d world_from_robot =
      Eigen::AngleAxisd(robot_in_world.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (frame == TrajectoryFrame::kBody) {
    p.position = Eigen::Vector3d(robot_in_world.x, robot_in_world.y, 0);
    p.orientation = Eigen::Quaterniond(world_from_robot);
  } else {
    p.position = Eigen::Vector3d(robot_in_world.x, robot_in_world.y, camera_height);
    p.orientation = Eigen::Quaterniond(world_from_robot * robot_from_camera);
  }
  p.orientation.normalize();
  return p;
}

}  // namespace slowmark
