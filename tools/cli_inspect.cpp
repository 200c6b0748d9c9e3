// slowmark inspect: validates a recording (core/recording.h) and prints a summary.
//
// Every check of ReadRecording() runs first, so a bad recording fails with its one-line
// error (file, line, field) and exit code 1 before anything is printed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/geometry.h"
#include "core/recording.h"
#include "core/truth.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct InspectArgs {
  std::string recording;  // folder
  bool decode = false;    // decode every image fully
};

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

double Degrees(double rad) { return rad * 180.0 / kPi; }

std::string CameraText(const CameraModel& c) {
  std::string text = ToString(c.type) + " " + std::to_string(c.width) + "x" +
                     std::to_string(c.height);
  if (c.type == CameraModelType::kPanorama)
    return text + ", vertical fov " + Fixed(Degrees(c.vertical_fov), 1) + " deg, centre " +
           Fixed(Degrees(c.center_elevation), 1) + " deg";
  text += ", fx " + Fixed(c.fx, 1) + " fy " + Fixed(c.fy, 1) + " cx " + Fixed(c.cx, 1) + " cy " +
          Fixed(c.cy, 1);
  if (c.type == CameraModelType::kFisheye)
    text += ", k " + Fixed(c.k[0], 4) + " " + Fixed(c.k[1], 4) + " " + Fixed(c.k[2], 4) + " " +
            Fixed(c.k[3], 4);
  if (c.HasDistortion()) {
    text += ", distortion k1 k2 p1 p2 k3";
    for (double d : c.distortion) text += " " + Fixed(d, 5);
  }
  return text;
}

std::vector<Pose2> Poses(const Recording& rec, bool odometry) {
  std::vector<Pose2> poses;
  for (const FrameRecord& f : rec.frames) {
    const auto& p = odometry ? f.odom : f.truth;
    if (p) poses.push_back(*p);
  }
  return poses;
}

double PathLength(const std::vector<Pose2>& poses) {
  double length = 0;
  for (size_t i = 1; i < poses.size(); ++i)
    length += std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
  return length;
}

void PrintArea(const std::vector<Pose2>& poses) {
  std::vector<cv::Point2f> points;
  double min_x = poses[0].x, max_x = min_x, min_y = poses[0].y, max_y = min_y;
  for (const Pose2& p : poses) {
    points.emplace_back(float(p.x), float(p.y));
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  const double hull_area = hull.size() >= 3 ? cv::contourArea(hull) : 0.0;
  std::cout << "area covered: " << Fixed(hull_area, 1) << " m^2 (convex hull of truth positions); "
            << "bounding box " << Fixed(max_x - min_x, 2) << " x " << Fixed(max_y - min_y, 2)
            << " m, x " << Fixed(min_x, 2) << ".." << Fixed(max_x, 2) << ", y "
            << Fixed(min_y, 2) << ".." << Fixed(max_y, 2) << "\n";
}

// Odometry expressed in the truth frame by aligning the first frame that has both, then the
// error at the last frame that has both.
void PrintDrift(const Recording& rec, double truth_length) {
  const FrameRecord* first = nullptr;
  const FrameRecord* last = nullptr;
  for (const FrameRecord& f : rec.frames)
    if (f.truth && f.odom) {
      if (!first) first = &f;
      last = &f;
    }
  if (!first || first == last) return;
  const double rot = first->truth->yaw - first->odom->yaw;
  const double c = std::cos(rot), s = std::sin(rot);
  const double dx = last->odom->x - first->odom->x, dy = last->odom->y - first->odom->y;
  const double x = first->truth->x + c * dx - s * dy;
  const double y = first->truth->y + s * dx + c * dy;
  const double error = std::hypot(x - last->truth->x, y - last->truth->y);
  const double yaw_error = WrapAngle(last->odom->yaw + rot - last->truth->yaw);
  std::cout << "odometry drift at the end: " << Fixed(error, 3) << " m";
  if (truth_length > 0) std::cout << " (" << Fixed(100.0 * error / truth_length, 1) << "% of path)";
  std::cout << ", heading " << Fixed(Degrees(yaw_error), 2) << " deg\n";
}

void PrintZones(const Recording& rec) {
  std::map<std::string, int> counts;
  for (const FrameRecord& f : rec.frames) ++counts[f.zone.empty() ? "(none)" : f.zone];
  std::cout << "zones: yes (";
  bool first = true;
  for (const auto& [name, n] : counts) {
    std::cout << (first ? "" : ", ") << name << ": " << n;
    first = false;
  }
  std::cout << ")\n";
}

void PrintTruthFile(const Recording& rec) {
  const std::vector<TruthRow> rows = ReadTruth(rec.dir / "truth.csv");
  std::set<int> tags, landmarks;
  long visible = 0;
  for (const TruthRow& r : rows) {
    (r.kind == "tag" ? tags : landmarks).insert(r.id);
    visible += r.visible;
  }
  std::cout << "truth.csv: yes (" << rows.size() << " boxes, " << visible << " visible; "
            << tags.size() << " tags, " << landmarks.size() << " landmarks)\n";
}

void RunInspect(const InspectArgs& args) {
  ReadRecordingOptions options;
  options.decode_images = args.decode;
  const Recording rec = ReadRecording(args.recording, options);
  const auto& frames = rec.frames;
  const double duration = frames.back().t - frames.front().t;
  std::cout << "recording: " << rec.dir.string() << " (format version "
            << rec.info.format_version << ")\n";
  std::cout << "frames: " << frames.size() << " (ids " << frames.front().frame << ".."
            << frames.back().frame << ")\n";
  std::cout << "duration: " << Fixed(duration, 2) << " s (declared frame rate "
            << Fixed(rec.info.frame_rate, 2) << " Hz";
  if (duration > 0) std::cout << ", measured " << Fixed((frames.size() - 1) / duration, 2) << " Hz";
  std::cout << ")\n";
  std::cout << "camera: " << CameraText(rec.info.camera) << "; height "
            << Fixed(rec.info.camera_height, 3) << " m\n";

  const std::vector<Pose2> truth = Poses(rec, false);
  const double truth_length = PathLength(truth);
  if (truth.empty()) {
    std::cout << "truth: no\n";
  } else {
    std::cout << "truth: yes (" << truth.size() << " of " << frames.size() << " frames)\n";
    std::cout << "path length: " << Fixed(truth_length, 2) << " m\n";
    PrintArea(truth);
  }
  const std::vector<Pose2> odom = Poses(rec, true);
  if (odom.empty()) {
    std::cout << "odometry: no\n";
  } else {
    std::cout << "odometry: yes (" << odom.size() << " of " << frames.size()
              << " frames, path length " << Fixed(PathLength(odom), 2) << " m)\n";
    PrintDrift(rec, truth_length);
  }
  if (rec.has_zones) PrintZones(rec);
  else std::cout << "zones: no\n";
  if (rec.has_truth_file) PrintTruthFile(rec);
  else std::cout << "truth.csv: no\n";
  std::cout << "valid: yes\n";
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Validate a recording and print a summary: frames, duration, path length, area covered,\n"
      "camera, and whether truth, odometry, zones and truth.csv are present. A bad recording\n"
      "fails with one line naming the file, the line and the field (exit code 1).");
  Input(cmd->add_option("--recording", args->recording, "Recording folder"))->required();
  cmd->add_flag("--decode", args->decode,
                "Also decode every image fully (finds truncated files; slower)");
  SetCallback(cmd, [args]() { RunInspect(*args); });
}

}  // namespace slowmark::cli
