#include "poses/recording_import.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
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
#include "poses/text_lines.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

using text::FirstDataLine;
using text::Lower;

constexpr double kDeg = kPi / 180.0;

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

// The odometry and truth of every frame, at its time (FillPoses).
void FillPoseTracks(const ImportOptions& o, const PoseTracks& tracks, std::vector<FrameRecord>* frames,
                    ImportReport* report) {
  if (!o.odometry_file.empty())
    report->odometry_frames =
        FillPoses(tracks.odometry, "odometry", o.odometry_file, frames, &FrameRecord::odom, &report->warnings);
  if (!o.truth_file.empty())
    report->truth_frames =
        FillPoses(tracks.truth, "truth", o.truth_file, frames, &FrameRecord::truth, &report->warnings);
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
  Progress bar(o.link ? "import (link)" : "import (copy)", long(selected.size()), DefaultProgressOptions());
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
  FillPoseTracks(o, tracks, &frames, report);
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

// The frames a video import will write, for the progress bar (0 when the video does not say).
long ExpectedVideoFrames(const ImportOptions& o, const cv::VideoCapture& capture) {
  const long count = long(capture.get(cv::CAP_PROP_FRAME_COUNT));
  long expected = count > 0 ? count : 0;
  if (o.end >= 0 && expected > 0) expected = std::min(expected, o.end);
  expected = std::max(0L, (expected - o.start + o.every - 1) / o.every);
  if (o.max_frames > 0) expected = std::min(expected, o.max_frames);
  return expected;
}

// The time of video frame `index` (s): from the timestamps file, --fps or the video; checked to
// be finite and after the last frame kept.
double VideoFrameTime(const ImportOptions& o, const std::vector<double>& stamps, const std::vector<long>& ts_lines,
                      const cv::VideoCapture& capture, long index, const std::vector<FrameRecord>& frames) {
  const std::string file = o.video_file.string();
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
            "time not increasing (" + FormatNumber(t) + " s after " + FormatNumber(frames.back().t) +
                " s); give --fps or a timestamps file");
  return t;
}

// The grabbed frame, decoded to 8-bit grey or BGR.
void RetrieveFrame(cv::VideoCapture& capture, const std::string& file, long index, cv::Mat* image) {
  if (!capture.retrieve(*image) || image->empty())
    ThrowAt(file, 0, "frame " + std::to_string(index), "OpenCV cannot decode this frame");
  if (image->depth() != CV_8U) image->convertTo(*image, CV_8U);
  if (image->channels() == 4) cv::cvtColor(*image, *image, cv::COLOR_BGRA2BGR);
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
    const double t = VideoFrameTime(o, stamps, ts_lines, capture, index, frames);
    RetrieveFrame(capture, file, index, &image);
    if (!writer) {
      size = image.size();
      report->camera = MakeCamera(o, size.width, size.height);
      RecordingWriterOptions wo;
      wo.overwrite = o.overwrite;
      wo.image_extension = o.video_image_extension;
      wo.jpeg_quality = o.jpeg_quality;
      writer = std::make_unique<RecordingWriter>(
          out_dir, MakeInfo(o, report->camera, nominal, report->time_source), wo);
      bar = std::make_unique<Progress>("import (video)", ExpectedVideoFrames(o, capture), DefaultProgressOptions());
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
  FillPoseTracks(o, tracks, &frames, report);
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
