#include "poses/recording_import.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <opencv2/core/persistence.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/limits.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/recording.h"
#include "core/reproject.h"
#include "poses/colmap_model.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

constexpr double kDeg = kPi / 180.0;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

// Parses a whole string as a finite double; nullopt otherwise.
std::optional<double> ToNumber(const std::string& text) {
  const std::string t = Trim(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (*end != '\0') return std::nullopt;
  return v;
}

// The first line that is neither blank nor a '#' comment, or "" when none.
std::string FirstDataLine(const fs::path& file) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const std::string t = Trim(line);
    if (!t.empty() && t[0] != '#') return t;
  }
  return "";
}

// ---------------------------------------------------------------------------------------
// SE(2)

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

// ---------------------------------------------------------------------------------------
// camera

// The comma-separated numbers of a spec; their count must be one of `counts`.
std::vector<double> SpecNumbers(const std::string& spec, const std::string& values,
                                const std::vector<std::string>& names,
                                const std::vector<size_t>& counts) {
  std::vector<std::string> parts;
  std::stringstream in(values);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  if (!values.empty() && values.back() == ',') parts.push_back("");
  std::string expected;
  size_t open = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    if (std::find(counts.begin(), counts.end(), i) != counts.end() && i > 0) {
      expected += "[";
      ++open;
    }
    expected += (i ? "," : "") + names[i];
  }
  expected += std::string(open, ']');
  if (std::find(counts.begin(), counts.end(), parts.size()) == counts.end())
    throw UsageError("--camera '" + spec + "': expected " + expected + " (got " +
                     std::to_string(parts.size()) + " numbers)");
  std::vector<double> out;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::optional<double> v = ToNumber(parts[i]);
    if (!v || !std::isfinite(*v))
      throw UsageError("--camera '" + spec + "': field '" + names[i] + "': not a finite number ('" +
                       parts[i] + "')");
    out.push_back(*v);
  }
  return out;
}

// A pinhole with OpenCV's distortion {k1, k2, p1, p2, k3} (all zero: the ideal pinhole).
CameraModel PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                          const std::array<double, 5>& k1_k2_p1_p2_k3) {
  return CameraModel::PinholeWithDistortion(width, height, fx, fy, cx, cy, k1_k2_p1_p2_k3);
}

// COLMAP's cameras.txt with one camera; its principal point moved to integer pixel centres.
CameraModel ReadColmapCalibration(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  std::map<uint32_t, ColmapCamera> cameras;
  try {
    cameras = ReadCamerasText(path);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) +
                " (a .txt calibration is read as COLMAP's cameras.txt: CAMERA_ID MODEL WIDTH "
                "HEIGHT PARAMS; for other files give --camera)");
  }
  if (cameras.size() != 1)
    ThrowAt(file, 0, "CAMERA_ID",
            std::to_string(cameras.size()) +
                " cameras: an import takes one camera (keep its line only)");
  const ColmapCamera& cam = cameras.begin()->second;
  if (cam.width != width || cam.height != height)
    ThrowAt(file, 0, "WIDTH",
            "the camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                " but the images are " + std::to_string(width) + "x" + std::to_string(height));
  const std::vector<double>& p = cam.params;
  const auto need = [&](size_t n) {
    if (p.size() != n)
      ThrowAt(file, 0, "PARAMS",
              cam.model + " has " + std::to_string(n) + " parameters, got " +
                  std::to_string(p.size()));
  };
  const Eigen::Vector2d shift = SlowmarkPixelFromColmap(Eigen::Vector2d::Zero());
  const auto pinhole = [&](double fx, double fy, double cx, double cy,
                           const std::array<double, 5>& d) {
    return PinholeCamera(width, height, fx, fy, cx + shift.x(), cy + shift.y(), d);
  };
  CameraModel c;
  try {
    if (cam.model == "SIMPLE_PINHOLE") {
      need(3);
      c = pinhole(p[0], p[0], p[1], p[2], {0, 0, 0, 0, 0});
    } else if (cam.model == "PINHOLE") {
      need(4);
      c = pinhole(p[0], p[1], p[2], p[3], {0, 0, 0, 0, 0});
    } else if (cam.model == "SIMPLE_RADIAL") {
      need(4);
      c = pinhole(p[0], p[0], p[1], p[2], {p[3], 0, 0, 0, 0});
    } else if (cam.model == "RADIAL") {
      need(5);
      c = pinhole(p[0], p[0], p[1], p[2], {p[3], p[4], 0, 0, 0});
    } else if (cam.model == "OPENCV") {
      need(8);
      c = pinhole(p[0], p[1], p[2], p[3], {p[4], p[5], p[6], p[7], 0});
    } else if (cam.model == "FULL_OPENCV") {
      need(12);
      if (p[9] != 0 || p[10] != 0 || p[11] != 0)
        ThrowAt(file, 0, "PARAMS",
                "FULL_OPENCV's rational coefficients k4, k5, k6 must be 0 (not supported)");
      c = pinhole(p[0], p[1], p[2], p[3], {p[4], p[5], p[6], p[7], p[8]});
    } else if (cam.model == "OPENCV_FISHEYE") {
      need(8);
      c = CameraModel::Fisheye(width, height, p[0], p[1], p[2] + shift.x(), p[3] + shift.y(),
                               {p[4], p[5], p[6], p[7]});
    } else {
      ThrowAt(file, 0, "MODEL",
              "COLMAP model " + cam.model +
                  " is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, "
                  "FULL_OPENCV, OPENCV_FISHEYE are)");
    }
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "PARAMS", e.what());
  }
  return c;
}

cv::Mat ReadMatrix(const cv::FileStorage& fs, const char* key, const std::string& file) {
  const cv::FileNode node = fs[key];
  if (node.empty()) ThrowAt(file, 0, key, "missing (an OpenCV calibration file has it)");
  // OpenCV allocates the stated rows x cols before reading the data (cols: 2^31 asked 17 GB):
  // bound them first. A camera matrix has 9 values, distortion coefficients at most 14.
  const bool sized = node.isMap() && node["rows"].isInt() && node["cols"].isInt() && int(node["rows"]) >= 1 &&
                     int(node["cols"]) >= 1 && int(node["rows"]) <= 16 && int(node["cols"]) <= 16;
  if (!sized) ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix) of at most 16 x 16 values");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix)");
  }
  if (m.empty()) ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix)");
  m.convertTo(m, CV_64F);
  for (int i = 0; i < int(m.total()); ++i)
    if (!std::isfinite(m.at<double>(i))) ThrowAt(file, 0, key, "must be finite");
  return m;
}

void CheckStatedSize(const cv::FileStorage& fs, const char* key, int actual,
                     const std::string& file) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return;
  if (!node.isInt() && !node.isReal()) ThrowAt(file, 0, key, "must be a number of pixels");
  const double stated = double(node);  // compared as a double: int(4.7e38) is undefined
  if (stated != double(actual))
    ThrowAt(file, 0, key,
            FormatNumber(stated) + " px, but the images are " + std::to_string(actual) +
                " px (calibrated at another resolution?)");
}

CameraModel ReadOpenCvCalibration(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  cv::FileStorage fs;
  try {
    fs.open(file, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    ThrowAt(file, 0, "", "not an OpenCV calibration file (YAML/XML): " + std::string(e.err));
  } catch (const std::exception& e) {  // OpenCV's parser lets std::length_error out on some malformed text
    ThrowAt(file, 0, "", "not an OpenCV calibration file (YAML/XML): " + std::string(e.what()));
  }
  if (!fs.isOpened()) ThrowAt(file, 0, "", "cannot be opened as an OpenCV FileStorage file");
  // fs[key] asserts (cv::Exception) unless the top level is a map.
  if (!fs.root().isMap()) ThrowAt(file, 0, "", "not an OpenCV calibration file: the top level is not a map of keys");
  CheckStatedSize(fs, "image_width", width, file);
  CheckStatedSize(fs, "image_height", height, file);
  const cv::Mat k = ReadMatrix(fs, "camera_matrix", file);
  if (k.rows != 3 || k.cols != 3) ThrowAt(file, 0, "camera_matrix", "must be 3x3");
  const cv::Mat d = ReadMatrix(fs, "distortion_coefficients", file);
  const cv::FileNode fisheye_node = fs["fisheye_model"];
  const bool fisheye = !fisheye_node.empty() && int(fisheye_node) != 0;
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1);
  const double cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
  if (k.at<double>(0, 1) != 0)
    ThrowAt(file, 0, "camera_matrix", "non-zero skew is not supported");
  std::vector<double> coeffs(d.begin<double>(), d.end<double>());
  CameraModel c;
  if (fisheye) {
    if (coeffs.size() != 4)
      ThrowAt(file, 0, "distortion_coefficients",
              "a fisheye calibration has 4 coefficients (k1..k4), got " +
                  std::to_string(coeffs.size()));
    c = CameraModel::Fisheye(width, height, fx, fy, cx, cy,
                             {coeffs[0], coeffs[1], coeffs[2], coeffs[3]});
  } else {
    if (coeffs.size() < 4)
      ThrowAt(file, 0, "distortion_coefficients",
              "expected 4, 5, 8, 12 or 14 coefficients (k1, k2, p1, p2[, k3, ...]), got " +
                  std::to_string(coeffs.size()));
    for (size_t i = 5; i < coeffs.size(); ++i)
      if (coeffs[i] != 0)
        ThrowAt(file, 0, "distortion_coefficients",
                "coefficient " + std::to_string(i + 1) +
                    " (k4 and beyond: rational, thin prism, tilt) is non-zero: only k1, k2, p1, "
                    "p2, k3 are supported");
    const std::array<double, 5> d{
        {coeffs[0], coeffs[1], coeffs[2], coeffs[3], coeffs.size() > 4 ? coeffs[4] : 0.0}};
    try {
      c = PinholeCamera(width, height, fx, fy, cx, cy, d);
    } catch (const UsageError& e) {
      ThrowAt(file, 0, "camera_matrix", e.what());
    }
  }
  try {
    c.Check();
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "camera_matrix", e.what());
  }
  return c;
}

// ---------------------------------------------------------------------------------------
// import stages

struct SelectedFrame {
  long index = 0;  // input index = frame id
  double t = 0;    // s
  fs::path file;   // image folders
};

bool Selected(const ImportOptions& o, long index) {
  return index >= o.start && (o.end < 0 || index < o.end) && (index - o.start) % o.every == 0;
}

nlohmann::json SourceJson(const ImportOptions& o, const std::string& time_source) {
  nlohmann::json j;
  j["tool"] = "slowmark import";
  if (!o.images_dir.empty()) j["images"] = o.images_dir.string();
  if (!o.video_file.empty()) j["video"] = o.video_file.string();
  j["every"] = o.every;
  j["start"] = o.start;
  if (o.end >= 0) j["end"] = o.end;
  if (o.max_frames > 0) j["max_frames"] = o.max_frames;
  j["time_source"] = time_source;
  if (!o.timestamps_file.empty()) j["timestamps"] = o.timestamps_file.string();
  if (o.fps > 0) j["fps"] = o.fps;
  if (!o.camera.empty()) j["camera"] = o.camera;
  if (!o.calibration_file.empty()) j["calibration"] = o.calibration_file.string();
  j["pitch_deg"] = o.camera_pitch / kDeg;
  if (!o.odometry_file.empty()) {
    j["odometry"] = o.odometry_file.string();
    j["odometry_frame"] = ToString(o.odometry_frame);
  }
  if (!o.truth_file.empty()) {
    j["truth"] = o.truth_file.string();
    j["truth_frame"] = ToString(o.truth_frame);
  }
  j["link"] = o.link;
  return j;
}

CameraModel MakeCamera(const ImportOptions& o, int width, int height) {
  return o.camera.empty() ? ReadCalibrationFile(o.calibration_file, width, height)
                          : ParseCameraSpec(o.camera, width, height);
}

RecordingInfo MakeInfo(const ImportOptions& o, const CameraModel& camera, double frame_rate,
                       const std::string& time_source) {
  RecordingInfo info;
  info.camera = camera;
  info.robot_from_camera = ViewRotation(0.0, o.camera_pitch);
  info.camera_height = o.camera_height;
  info.frame_rate = frame_rate;
  info.source = SourceJson(o, time_source);
  return info;
}

// Nominal rate of frames at these times (Hz): frames per second over their span.
double RateOf(const std::vector<SelectedFrame>& frames, double fallback) {
  if (frames.size() < 2) return fallback > 0 ? fallback : 1.0;
  return double(frames.size() - 1) / (frames.back().t - frames.front().t);
}

ProgressOptions BarOptions(const ImportOptions& o) {
  ProgressOptions p = DefaultProgressOptions();
  if (!o.progress) p.quiet = true;
  return p;
}

struct PoseTracks {
  std::vector<TimedPose2> odometry, truth;
};

PoseTracks ReadPoseTracks(const ImportOptions& o) {
  PoseTracks tracks;
  const Eigen::Matrix3d robot_from_camera = ViewRotation(0.0, o.camera_pitch);
  if (!o.odometry_file.empty())
    tracks.odometry = ReadPoseFile(o.odometry_file, o.odometry_frame, robot_from_camera);
  if (!o.truth_file.empty()) {
    const std::string first = FirstDataLine(o.truth_file);
    if (first.find(',') != std::string::npos)
      ThrowAt(o.truth_file.string(), 0, "",
              "--truth must be a TUM trajectory ('t x y z qx qy qz qw', spaces)");
    tracks.truth = ReadPoseFile(o.truth_file, o.truth_frame, robot_from_camera);
  }
  return tracks;
}

// Fills frame poses from a track; returns how many frames got one, warns about the rest.
long FillPoses(const std::vector<TimedPose2>& track, const std::string& what,
               const fs::path& file, std::vector<FrameRecord>* frames,
               std::optional<Pose2> FrameRecord::*member, std::vector<std::string>* warnings) {
  long filled = 0;
  for (FrameRecord& f : *frames) {
    f.*member = InterpolatePose2(track, f.t);
    if (f.*member) ++filled;
  }
  const long outside = long(frames->size()) - filled;
  if (outside > 0) {
    std::ostringstream w;
    w << outside << " of " << frames->size() << " frames lie outside the " << what
      << " time span [" << FormatNumber(track.front().t) << ", " << FormatNumber(track.back().t)
      << "] s of " << file.string() << ": their " << what
      << " is empty (never extrapolated)";
    if (filled == 0)
      w << "; no frame overlaps it: are the frame times (" << FormatNumber(frames->front().t)
        << " .. " << FormatNumber(frames->back().t) << " s) on the same clock?";
    warnings->push_back(w.str());
  }
  return filled;
}

void CheckTimesIncrease(const std::vector<SelectedFrame>& frames, const std::string& source) {
  for (size_t i = 1; i < frames.size(); ++i)
    if (!(frames[i].t > frames[i - 1].t))
      ThrowAt(source, 0, "frame " + std::to_string(frames[i].index),
              "time not increasing (" + FormatNumber(frames[i].t) + " s after " +
                  FormatNumber(frames[i - 1].t) + " s); give --fps or a timestamps file");
}

std::vector<double> TimestampsFor(const ImportOptions& o, std::vector<long>* lines) {
  if (o.timestamps_file.empty()) return {};
  return ReadTimestamps(o.timestamps_file, lines);
}

// Image folder: selection, times, sizes, then copy or link.
std::vector<FrameRecord> ImportImages(const ImportOptions& o, const fs::path& out_dir,
                                      ImportReport* report) {
  const std::vector<fs::path> files = ListImageFiles(o.images_dir);
  report->input_frames = long(files.size());
  std::vector<long> ts_lines;
  const std::vector<double> stamps = TimestampsFor(o, &ts_lines);
  if (!o.timestamps_file.empty() && stamps.size() != files.size())
    ThrowAt(o.timestamps_file.string(),
            stamps.size() < files.size() ? ts_lines.back() + 1 : ts_lines[files.size()], "t",
            std::to_string(stamps.size()) + " times for " + std::to_string(files.size()) +
                " images in " + o.images_dir.string() +
                ": give one time per image, in the images' name order");
  report->time_source = o.timestamps_file.empty() ? "fps" : "timestamps file";
  const PoseTracks tracks = ReadPoseTracks(o);  // fail on bad pose files before any copy
  std::vector<SelectedFrame> selected;
  for (long i = 0; i < long(files.size()); ++i) {
    if (!Selected(o, i)) continue;
    if (o.max_frames > 0 && long(selected.size()) >= o.max_frames) break;
    selected.push_back({i, stamps.empty() ? double(i) / o.fps : stamps[size_t(i)], files[size_t(i)]});
  }
  if (selected.empty())
    throw UsageError("no frame selected: " + std::to_string(files.size()) + " images in " +
                     o.images_dir.string() + ", --start " + std::to_string(o.start) +
                     (o.end >= 0 ? ", --end " + std::to_string(o.end) : std::string()));
  CheckTimesIncrease(selected, o.images_dir.string());

  const cv::Size size = ImageFileSize(selected.front().file);
  if (size.width <= 0 || size.height <= 0)
    ThrowAt(selected.front().file.string(), 0, "", "image unreadable (corrupt or not an image)");
  report->camera = MakeCamera(o, size.width, size.height);
  RecordingWriterOptions wo;
  wo.overwrite = o.overwrite;
  RecordingWriter writer(out_dir, MakeInfo(o, report->camera, RateOf(selected, o.fps),
                                           report->time_source),
                         wo);
  report->frame_rate = RateOf(selected, o.fps);

  std::vector<FrameRecord> frames;
  frames.reserve(selected.size());
  Progress bar(o.link ? "import (link)" : "import (copy)", long(selected.size()), BarOptions(o));
  for (const SelectedFrame& s : selected) {
    const cv::Size this_size = ImageFileSize(s.file);
    if (this_size.width <= 0 || this_size.height <= 0)
      ThrowAt(s.file.string(), 0, "", "image unreadable (corrupt or not an image)");
    if (this_size != size)
      ThrowAt(s.file.string(), 0, "",
              "images of mixed size: this one is " + std::to_string(this_size.width) + "x" +
                  std::to_string(this_size.height) + " but the first, " +
                  selected.front().file.filename().string() + ", is " +
                  std::to_string(size.width) + "x" + std::to_string(size.height));
    FrameRecord f;
    f.frame = s.index;
    f.t = s.t;
    f.image = writer.AddImageFile(s.index, s.file, o.link);
    frames.push_back(std::move(f));
    bar.Advance();
  }
  bar.Finish();
  report->linked = o.link;
  if (!o.odometry_file.empty())
    report->odometry_frames = FillPoses(tracks.odometry, "odometry", o.odometry_file, &frames,
                                        &FrameRecord::odom, &report->warnings);
  if (!o.truth_file.empty())
    report->truth_frames = FillPoses(tracks.truth, "truth", o.truth_file, &frames,
                                     &FrameRecord::truth, &report->warnings);
  writer.Commit(frames, !o.odometry_file.empty(), false);
  return frames;
}

// Opens a video with FFmpeg first, then any backend, with OpenCV's and FFmpeg's own log
// lines silenced: a video OpenCV cannot open is one error line, not backend noise.
cv::VideoCapture OpenVideoQuietly(const std::string& file) {
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET unless the user set a level
  const cv::utils::logging::LogLevel level =
      cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::VideoCapture capture;
  try {
    if (!capture.open(file, cv::CAP_FFMPEG)) capture.open(file, cv::CAP_ANY);
  } catch (const cv::Exception&) {
    capture.release();
  }
  cv::utils::logging::setLogLevel(level);
  return capture;
}

// Video: frames decoded one by one, times from the file, the video or fps.
std::vector<FrameRecord> ImportVideo(const ImportOptions& o, const fs::path& out_dir,
                                     ImportReport* report) {
  const std::string file = o.video_file.string();
  std::error_code ec;
  if (!fs::is_regular_file(o.video_file, ec)) ThrowAt(file, 0, "", "missing or not a file");
  cv::VideoCapture capture = OpenVideoQuietly(file);
  if (!capture.isOpened())
    ThrowAt(file, 0, "", "OpenCV cannot open this video (no backend or codec for it)");
  std::vector<long> ts_lines;
  const std::vector<double> stamps = TimestampsFor(o, &ts_lines);
  report->time_source =
      !stamps.empty() ? "timestamps file" : (o.fps > 0 ? "fps" : "video time stamps");
  const double video_fps = capture.get(cv::CAP_PROP_FPS);
  const double nominal =
      (o.fps > 0 ? o.fps : (video_fps > 0 && std::isfinite(video_fps) ? video_fps : 1.0)) /
      double(o.every);
  const long count = long(capture.get(cv::CAP_PROP_FRAME_COUNT));
  long expected = count > 0 ? count : 0;
  if (o.end >= 0 && expected > 0) expected = std::min(expected, o.end);
  expected = std::max(0L, (expected - o.start + o.every - 1) / o.every);
  if (o.max_frames > 0) expected = std::min(expected, o.max_frames);

  const PoseTracks tracks = ReadPoseTracks(o);  // fail on bad pose files before decoding
  std::unique_ptr<RecordingWriter> writer;
  std::unique_ptr<Progress> bar;
  std::vector<FrameRecord> frames;
  cv::Size size;
  cv::Mat image;
  long index = 0;
  for (;; ++index) {
    if (o.end >= 0 && index >= o.end) break;
    if (o.max_frames > 0 && long(frames.size()) >= o.max_frames) break;
    if (!capture.grab()) break;
    if (!Selected(o, index)) continue;
    double t;
    if (!stamps.empty()) {
      if (index >= long(stamps.size()))
        ThrowAt(o.timestamps_file.string(), ts_lines.back() + 1, "t",
                "only " + std::to_string(stamps.size()) + " times, but " + file +
                    " has more frames: give one time per video frame");
      t = stamps[size_t(index)];
    } else if (o.fps > 0) {
      t = double(index) / o.fps;
    } else {
      t = capture.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    }
    if (!std::isfinite(t)) ThrowAt(file, 0, "frame " + std::to_string(index), "no time stamp; give --fps");
    if (!frames.empty() && !(t > frames.back().t))
      ThrowAt(file, 0, "frame " + std::to_string(index),
              "time not increasing (" + FormatNumber(t) + " s after " +
                  FormatNumber(frames.back().t) + " s); give --fps or a timestamps file");
    if (!capture.retrieve(image) || image.empty())
      ThrowAt(file, 0, "frame " + std::to_string(index), "OpenCV cannot decode this frame");
    if (image.depth() != CV_8U) image.convertTo(image, CV_8U);
    if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
    if (!writer) {
      size = image.size();
      report->camera = MakeCamera(o, size.width, size.height);
      RecordingWriterOptions wo;
      wo.overwrite = o.overwrite;
      wo.image_extension = o.video_image_extension;
      wo.jpeg_quality = o.jpeg_quality;
      writer = std::make_unique<RecordingWriter>(
          out_dir, MakeInfo(o, report->camera, nominal, report->time_source), wo);
      bar = std::make_unique<Progress>("import (video)", expected, BarOptions(o));
    } else if (image.size() != size) {
      ThrowAt(file, 0, "frame " + std::to_string(index),
              "frames of mixed size: " + std::to_string(image.cols) + "x" +
                  std::to_string(image.rows) + " after " + std::to_string(size.width) + "x" +
                  std::to_string(size.height));
    }
    FrameRecord f;
    f.frame = index;
    f.t = t;
    f.image = writer->WriteImage(index, image);
    frames.push_back(std::move(f));
    bar->Advance();
  }
  report->input_frames = index;
  if (!writer)
    ThrowAt(file, 0, "",
            index == 0 ? "OpenCV read no frame from this video"
                       : "no frame selected (" + std::to_string(index) + " frames read)");
  bar->Finish();
  report->frame_rate = nominal;
  if (!o.odometry_file.empty())
    report->odometry_frames = FillPoses(tracks.odometry, "odometry", o.odometry_file, &frames,
                                        &FrameRecord::odom, &report->warnings);
  if (!o.truth_file.empty())
    report->truth_frames = FillPoses(tracks.truth, "truth", o.truth_file, &frames,
                                     &FrameRecord::truth, &report->warnings);
  writer->Commit(frames, !o.odometry_file.empty(), false);
  return frames;
}

}  // namespace

// -----------------------------------------------------------------------------------------

void ImportOptions::Check() const {
  const char* kOwner = "ImportOptions";
  CheckOption(images_dir.empty() != video_file.empty(), kOwner, "images_dir/video_file",
              "give exactly one input: --images DIR or --video FILE",
              images_dir.empty() ? "neither" : "both");
  CheckOption(every >= 1 && every <= kMaxFrames, kOwner, "every", "must be 1..1000000", every);
  CheckOption(start >= 0, kOwner, "start", "must be >= 0", start);
  CheckOption(end == -1 || end > start, kOwner, "end", "must be > start (or -1: to the end)", end);
  CheckOption(max_frames >= 0 && max_frames <= kMaxFrames, kOwner, "max_frames",
              "must be 0..1000000 (0: no limit)", max_frames);
  CheckOption(std::isfinite(fps) && fps >= 0, kOwner, "fps", "must be > 0 Hz (or 0: not given)",
              fps);
  CheckOption(!(fps > 0 && !timestamps_file.empty()), kOwner, "fps",
              "give --fps or --timestamps, not both", fps);
  CheckOption(!images_dir.empty() ? (fps > 0 || !timestamps_file.empty()) : true, kOwner,
              "fps", "an image folder needs times: give --fps HZ or --timestamps FILE", fps);
  CheckOption(camera.empty() != calibration_file.empty(), kOwner, "camera/calibration_file",
              "give exactly one of --camera SPEC or --calibration FILE",
              camera.empty() ? "neither" : "both");
  CheckOption(std::isfinite(camera_height) && camera_height >= 0, kOwner, "camera_height",
              "must be >= 0 m", camera_height);
  CheckOption(std::isfinite(camera_pitch) && std::abs(camera_pitch) <= 0.5 * kPi + 1e-12,
              kOwner, "camera_pitch", "must be within +-90 deg (in rad)", camera_pitch);
  CheckOption(!(link && !video_file.empty()), kOwner, "link",
              "--link needs an image folder (video frames are encoded)", link);
  CheckOption(video_image_extension == ".jpg" || video_image_extension == ".png", kOwner,
              "video_image_extension", "must be .jpg or .png", video_image_extension);
  CheckOption(jpeg_quality >= 1 && jpeg_quality <= 100, kOwner, "jpeg_quality",
              "must be in 1..100", jpeg_quality);
}

void ImportReport::Print(std::ostream& out) const {
  out << "imported " << frames << " of " << input_frames
      << (input_frames == 1 ? " input frame" : " input frames") << " into " << out_dir.string()
      << "\n";
  out << "camera: " << ToString(camera.type) << " " << camera.width << "x" << camera.height
      << "; times " << FormatNumber(first_t) << " .. " << FormatNumber(last_t) << " s from the "
      << time_source << " (" << FormatFixed(frame_rate, 3) << " Hz); images "
      << (linked ? "hard-linked" : "copied") << "; " << FormatFixed(seconds, 2) << " s ("
      << FormatFixed(seconds > 0 ? frames / seconds : 0, 0) << " frames/s)\n";
  if (has_odometry)
    out << "odometry: " << odometry_frames << " of " << frames << " frames\n";
  if (has_truth) out << "truth: " << truth_frames << " of " << frames << " frames\n";
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
}

ImportReport ImportRecording(const ImportOptions& options, const fs::path& out_dir) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  ImportReport report;
  report.out_dir = out_dir;
  const std::vector<FrameRecord> frames = options.images_dir.empty()
                                              ? ImportVideo(options, out_dir, &report)
                                              : ImportImages(options, out_dir, &report);
  report.frames = long(frames.size());
  report.first_t = frames.front().t;
  report.last_t = frames.back().t;
  report.has_odometry = !options.odometry_file.empty();
  report.has_truth = !options.truth_file.empty();
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

// -----------------------------------------------------------------------------------------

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

CameraModel ParseCameraSpec(const std::string& spec, int width, int height) {
  const size_t colon = spec.find(':');
  const std::string kind = Lower(Trim(spec.substr(0, colon)));
  const std::string values = colon == std::string::npos ? "" : spec.substr(colon + 1);
  CameraModel c;
  if (kind == "pinhole") {
    const std::vector<double> v = SpecNumbers(
        spec, values, {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"}, {4, 8, 9});
    std::array<double, 5> d{{0, 0, 0, 0, 0}};
    for (size_t i = 4; i < v.size(); ++i) d[i - 4] = v[i];
    try {
      c = PinholeCamera(width, height, v[0], v[1], v[2], v[3], d);
    } catch (const UsageError& e) {
      throw UsageError("--camera '" + spec + "': " + e.what());
    }
  } else if (kind == "fisheye") {
    const std::vector<double> v =
        SpecNumbers(spec, values, {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"}, {8});
    c = CameraModel::Fisheye(width, height, v[0], v[1], v[2], v[3], {v[4], v[5], v[6], v[7]});
  } else if (kind == "panorama") {
    const std::vector<double> v =
        SpecNumbers(spec, values, {"VFOV_DEG", "ELEVATION_DEG"}, {1, 2});
    if (!(v[0] > 0 && v[0] <= 180))
      throw UsageError("--camera '" + spec + "': field 'VFOV_DEG': must be in (0, 180] degrees");
    c = CameraModel::Panorama(width, height, v[0] * kDeg, v.size() > 1 ? v[1] * kDeg : 0.0);
  } else {
    throw UsageError("--camera '" + spec +
                     "': unknown model (expected pinhole:fx,fy,cx,cy[,k1,k2,p1,p2], "
                     "fisheye:fx,fy,cx,cy,k1,k2,k3,k4 or panorama:VFOV_DEG)");
  }
  try {
    c.Check();
  } catch (const UsageError& e) {
    throw UsageError("--camera '" + spec + "': " + e.what());
  }
  return c;
}

CameraModel ReadCalibrationFile(const fs::path& file, int width, int height) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) ThrowAt(file.string(), 0, "", "missing or not a file");
  if (Lower(file.extension().string()) == ".txt")
    return ReadColmapCalibration(file, width, height);
  return ReadOpenCvCalibration(file, width, height);
}

std::vector<fs::path> ListImageFiles(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowAt(dir.string(), 0, "", "not a folder");
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"};
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string ext = Lower(e.path().extension().string());
    if (std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions))
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  if (files.empty())
    ThrowAt(dir.string(), 0, "", "no images (png, jpg, jpeg, bmp, tif) in this folder");
  return files;
}

}  // namespace slowmark
