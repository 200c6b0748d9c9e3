#include "core/recording.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/image_file.h"
#include "core/limits.h"
#include "core/options.h"
#include "core/truth.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

const char* const kInfoFile = "recording.json";
const char* const kFramesFile = "frames.csv";
const char* const kTruthFile = "truth.csv";
const std::vector<std::string> kPoseColumns = {"frame", "t", "image", "x", "y", "yaw"};
const std::vector<std::string> kOdomColumns = {"odom_x", "odom_y", "odom_yaw"};
const char* const kZoneColumn = "zone";

// ---------------------------------------------------------------------------------------
// recording.json

const nlohmann::json& Member(const nlohmann::json& j, const std::string& key,
                             const std::string& path, const std::string& file) {
  if (!j.contains(key)) ThrowAt(file, 0, path, "missing");
  return j.at(key);
}

double FiniteNumber(const nlohmann::json& v, const std::string& path, const std::string& file) {
  if (!v.is_number()) ThrowAt(file, 0, path, "must be a number (got " + v.dump() + ")");
  const double d = v.get<double>();
  if (!std::isfinite(d)) ThrowAt(file, 0, path, "must be finite");
  return d;
}

Eigen::Matrix3d RotationFromJson(const nlohmann::json& v, const std::string& path,
                                 const std::string& file) {
  if (!v.is_array() || v.size() != 9)
    ThrowAt(file, 0, path, "must be an array of 9 numbers (3x3, row-major)");
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = FiniteNumber(v[i], path, file);
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6 || r.determinant() < 0)
    ThrowAt(file, 0, path, "must be a rotation matrix (orthonormal, determinant +1)");
  return r;
}

// End (one past the closing quote) of the JSON string starting at `open`.
size_t StringEnd(const std::string& text, size_t open) {
  for (size_t i = open + 1; i < text.size(); ++i) {
    if (text[i] == '\\') ++i;
    else if (text[i] == '"') return i + 1;
  }
  return text.size();
}

// Position of the member `key` directly inside the object whose '{' is at `open`, or npos.
size_t FindMember(const std::string& text, size_t open, const std::string& key) {
  int depth = 0;
  for (size_t i = open + 1; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const size_t end = StringEnd(text, i);
      const size_t after = text.find_first_not_of(" \t\r\n", end);
      if (depth == 0 && after != std::string::npos && text[after] == ':' &&
          text.compare(i + 1, end - i - 2, key) == 0 && end - i - 2 == key.size())
        return i;
      i = end - 1;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (depth-- == 0) return std::string::npos;
    }
  }
  return std::string::npos;
}

// Line (1-based) of the key at the end of a dotted path such as "camera.width", found by
// walking the objects of the text. Stops at the deepest component found, so a missing key
// reports its parent's line; 1 when nothing matches.
long JsonKeyLine(const std::string& text, const std::string& dotted) {
  size_t found = std::string::npos;
  size_t open = text.find('{');
  size_t start = 0;
  while (open != std::string::npos && start <= dotted.size()) {
    size_t end = dotted.find('.', start);
    if (end == std::string::npos) end = dotted.size();
    const size_t key = FindMember(text, open, dotted.substr(start, end - start));
    if (key == std::string::npos) break;
    found = key;
    const size_t colon = text.find(':', StringEnd(text, key));
    const size_t value = text.find_first_not_of(" \t\r\n", colon + 1);
    open = (value != std::string::npos && text[value] == '{') ? value : std::string::npos;
    start = end + 1;
  }
  if (found == std::string::npos) return 1;
  return 1 + long(std::count(text.begin(), text.begin() + long(found), '\n'));
}

// The last "key": before `byte`, for naming the field of a JSON syntax error.
std::string KeyBefore(const std::string& text, size_t byte) {
  size_t colon = text.rfind(':', std::min(byte, text.size()));
  while (colon != std::string::npos && colon > 0) {
    const size_t close = text.find_last_not_of(" \t\r\n", colon - 1);
    if (close != std::string::npos && text[close] == '"' && close > 0) {
      const size_t open = text.rfind('"', close - 1);
      if (open != std::string::npos) return text.substr(open + 1, close - open - 1);
    }
    if (colon == 0) break;
    colon = text.rfind(':', colon - 1);
  }
  return "(document)";
}

// ---------------------------------------------------------------------------------------
// images

std::string SizeText(const cv::Size& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// ---------------------------------------------------------------------------------------
// frames.csv

struct FramesLayout {
  size_t pose[6];
  int odom[3] = {-1, -1, -1};
  int zone = -1;
};

FramesLayout CheckFramesHeader(const CsvReader& csv) {
  const auto& header = csv.header();
  const std::string expected =
      "frame,t,image,x,y,yaw[,odom_x,odom_y,odom_yaw][,zone]";
  FramesLayout layout;
  size_t i = 0;
  const auto expect = [&](const std::string& name) {
    if (i >= header.size())
      ThrowAt(csv.path(), 1, name, "missing column (the header is " + expected + ")");
    if (header[i] != name) {
      const bool known = std::find(header.begin(), header.end(), name) != header.end();
      if (known)
        ThrowAt(csv.path(), 1, header[i],
                "column out of order: expected '" + name + "' here (the header is " +
                    expected + ")");
      ThrowAt(csv.path(), 1, name, "missing column (found '" + header[i] +
                                       "' instead; the header is " + expected + ")");
    }
    return i++;
  };
  for (int c = 0; c < 6; ++c) layout.pose[c] = expect(kPoseColumns[c]);
  if (i < header.size() && header[i] == kOdomColumns[0])
    for (int c = 0; c < 3; ++c) layout.odom[c] = int(expect(kOdomColumns[c]));
  if (i < header.size() && header[i] == kZoneColumn) layout.zone = int(i++);
  if (i < header.size())
    ThrowAt(csv.path(), 1, header[i], "unknown or extra column (the header is " + expected + ")");
  return layout;
}

// Three optional numbers that are all empty or all set.
// Positions within kMaxPositionM, headings within kMaxAngleRad (core/limits.h).
std::optional<Pose2> OptionalPose(const CsvReader& csv, size_t row, const size_t cols[3]) {
  std::optional<double> v[3];
  for (int c = 0; c < 3; ++c)
    v[c] = c < 2 ? csv.OptionalNumberWithin(row, cols[c], kMaxPositionM, "m")
                 : csv.OptionalNumberWithin(row, cols[c], kMaxAngleRad, "rad");
  const bool any = v[0] || v[1] || v[2];
  if (!any) return std::nullopt;
  for (int c = 0; c < 3; ++c)
    if (!v[c])
      csv.Fail(row, cols[c],
               "empty while '" + csv.header()[cols[(c + 1) % 3]] +
                   "' is set (a pose's three fields are all empty or all set)");
  return Pose2{*v[0], *v[1], *v[2]};
}

FrameRecord ParseFrameRow(const CsvReader& csv, size_t row, const FramesLayout& layout) {
  FrameRecord f;
  f.frame = csv.Integer(row, layout.pose[0]);
  if (f.frame < 0) csv.Fail(row, layout.pose[0], "must be >= 0");
  f.t = csv.NumberWithin(row, layout.pose[1], kMaxTimeS, "s");
  f.image = csv.Field(row, layout.pose[2]);
  if (f.image.empty()) csv.Fail(row, layout.pose[2], "empty, expected an image path");
  const fs::path image(f.image);
  if (image.is_absolute() ||
      std::find(image.begin(), image.end(), fs::path("..")) != image.end())
    csv.Fail(row, layout.pose[2], "must be a path inside the recording folder ('" + f.image + "')");
  f.truth = OptionalPose(csv, row, layout.pose + 3);
  if (layout.odom[0] >= 0) {
    const size_t cols[3] = {size_t(layout.odom[0]), size_t(layout.odom[1]),
                            size_t(layout.odom[2])};
    f.odom = OptionalPose(csv, row, cols);
  }
  if (layout.zone >= 0) f.zone = csv.Field(row, size_t(layout.zone));
  return f;
}

void CheckOrder(const CsvReader& csv, size_t row, const FramesLayout& layout,
                const FrameRecord& prev, const FrameRecord& cur) {
  const std::string prev_line = " on line " + std::to_string(csv.line(row - 1));
  if (cur.frame <= prev.frame)
    csv.Fail(row, layout.pose[0],
             "frame ids must increase (" + std::to_string(cur.frame) + " after " +
                 std::to_string(prev.frame) + prev_line + ")");
  if (!(cur.t > prev.t))
    csv.Fail(row, layout.pose[1],
             "time not increasing (" + FormatNumber(cur.t) + " s after " + FormatNumber(prev.t) +
                 " s" + prev_line + ")");
}

void CheckImage(const Recording& rec, const CsvReader& csv, size_t row, size_t col,
                bool check_size) {
  const fs::path path = rec.ImagePath(row);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) csv.Fail(row, col, "image missing: " + path.string());
  if (!check_size) return;
  const cv::Size size = ImageFileSize(path);
  if (size.width <= 0 || size.height <= 0)
    csv.Fail(row, col, "image unreadable (corrupt or not an image): " + path.string());
  const cv::Size expected(rec.info.camera.width, rec.info.camera.height);
  if (size != expected)
    csv.Fail(row, col,
             "image is " + SizeText(size) + " but recording.json's camera is " +
                 SizeText(expected) + ": " + path.string());
}

// Decodes every image in parallel (ImageFileProblem); reports the first failing row.
void DecodeImages(const Recording& rec, const CsvReader& csv, size_t col) {
  std::vector<std::string> problems(rec.frames.size());
  const cv::Size expected(rec.info.camera.width, rec.info.camera.height);
  cv::parallel_for_(cv::Range(0, int(rec.frames.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) problems[size_t(i)] = ImageFileProblem(rec.ImagePath(size_t(i)), expected);
  });
  for (size_t i = 0; i < problems.size(); ++i)
    if (!problems[i].empty()) csv.Fail(i, col, problems[i] + ": " + rec.ImagePath(i).string());
}

// Fills rec->frames, has_odometry and has_zones; rec->info must be read already.
void ReadFrames(const fs::path& file, const ReadRecordingOptions& options, Recording* rec) {
  FramesLayout layout;
  const CsvReader csv(file, [&layout](const CsvReader& c) { layout = CheckFramesHeader(c); });
  rec->has_odometry = layout.odom[0] >= 0;
  rec->has_zones = layout.zone >= 0;
  if (csv.rows() == 0)
    ThrowAt(csv.path(), 2, "frame", "the recording is empty: no frame rows after the header");
  std::vector<FrameRecord> frames;
  frames.reserve(csv.rows());
  for (size_t row = 0; row < csv.rows(); ++row) {
    frames.push_back(ParseFrameRow(csv, row, layout));
    if (row > 0) CheckOrder(csv, row, layout, frames[row - 1], frames[row]);
  }
  rec->frames = std::move(frames);
  for (size_t row = 0; row < csv.rows(); ++row)
    CheckImage(*rec, csv, row, layout.pose[2], options.check_images || options.decode_images);
  if (options.decode_images) DecodeImages(*rec, csv, layout.pose[2]);
}

void CheckTruthFrames(const fs::path& file, const std::vector<FrameRecord>& frames) {
  std::vector<long> lines;
  const std::vector<TruthRow> rows = ReadTruth(file, &lines);
  std::set<long> ids;
  for (const FrameRecord& f : frames) ids.insert(f.frame);
  for (size_t i = 0; i < rows.size(); ++i)
    if (!ids.count(rows[i].frame))
      ThrowAt(file.string(), lines[i], "frame",
              "frame " + std::to_string(rows[i].frame) + " is not in frames.csv");
}

// ---------------------------------------------------------------------------------------
// writing

void CheckPose(const std::optional<Pose2>& p, const std::string& what, size_t index) {
  if (p && !(std::isfinite(p->x) && std::isfinite(p->y) && std::isfinite(p->yaw)))
    throw Error("RecordingWriter: frame index " + std::to_string(index) + ": " + what +
                " pose is not finite");
}

void CheckFramesForCommit(const std::vector<FrameRecord>& frames, bool has_odometry,
                          bool has_zones, const fs::path& temp_dir) {
  const auto fail = [](size_t i, const std::string& msg) {
    throw Error("RecordingWriter: frame index " + std::to_string(i) + ": " + msg);
  };
  if (frames.empty()) throw Error("RecordingWriter: no frames: a recording needs at least one");
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    if (f.frame < 0) fail(i, "frame id must be >= 0");
    if (!std::isfinite(f.t)) fail(i, "t is not finite");
    if (i > 0 && f.frame <= frames[i - 1].frame) fail(i, "frame ids must increase");
    if (i > 0 && !(f.t > frames[i - 1].t)) fail(i, "time not increasing");
    if (f.image.empty() || !fs::is_regular_file(temp_dir / f.image))
      fail(i, "image '" + f.image + "' was not written");
    CheckPose(f.truth, "truth", i);
    CheckPose(f.odom, "odometry", i);
    if (f.odom && !has_odometry) fail(i, "has odometry but has_odometry is false");
    if (!f.zone.empty() && !has_zones) fail(i, "has a zone but has_zones is false");
    if (f.zone.find_first_of("\r\n") != std::string::npos) fail(i, "zone contains a newline");
  }
}

void AddPose(std::vector<std::string>* row, const std::optional<Pose2>& p) {
  row->push_back(p ? FormatNumber(p->x) : "");
  row->push_back(p ? FormatNumber(p->y) : "");
  row->push_back(p ? FormatNumber(p->yaw) : "");
}

std::string FramesCsv(const std::vector<FrameRecord>& frames, bool has_odometry,
                      bool has_zones) {
  std::vector<std::string> header = kPoseColumns;
  if (has_odometry) header.insert(header.end(), kOdomColumns.begin(), kOdomColumns.end());
  if (has_zones) header.push_back(kZoneColumn);
  CsvWriter csv(header);
  for (const FrameRecord& f : frames) {
    std::vector<std::string> row = {std::to_string(f.frame), FormatNumber(f.t), f.image};
    AddPose(&row, f.truth);
    if (has_odometry) AddPose(&row, f.odom);
    if (has_zones) row.push_back(f.zone);
    csv.AddRow(row);
  }
  return csv.str();
}

fs::path CheckedRelative(const std::string& relative) {
  const fs::path p(relative);
  if (relative.empty() || p.is_absolute() ||
      std::find(p.begin(), p.end(), fs::path("..")) != p.end())
    throw Error("RecordingWriter: '" + relative + "' must be a relative path inside the folder");
  return p;
}

}  // namespace

// -----------------------------------------------------------------------------------------

nlohmann::json RecordingInfo::ToJson() const {
  nlohmann::json j;
  j["format_version"] = format_version;
  j["camera"] = camera.ToJson();
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation.push_back(robot_from_camera(r, c));
  j["camera_in_robot"] = {{"robot_from_camera", rotation}, {"height", camera_height}};
  j["frame_rate"] = frame_rate;
  j["units"] = {{"length", "m"}, {"angle", "rad"}};
  j["source"] = source;
  return j;
}

RecordingInfo RecordingInfo::FromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) ThrowAt(file, 0, "(document)", "must be a JSON object");
  RecordingInfo info;
  const nlohmann::json& version = Member(j, "format_version", "format_version", file);
  if (!version.is_number_integer())
    ThrowAt(file, 0, "format_version", "must be an integer (got " + version.dump() + ")");
  if (version.get<long>() != kRecordingFormatVersion)
    ThrowAt(file, 0, "format_version",
            "unknown format version " + version.dump() + " (this slowmark reads version " +
                std::to_string(kRecordingFormatVersion) + ")");
  info.format_version = version.get<int>();
  info.camera = CameraModel::FromJson(Member(j, "camera", "camera", file), file);

  const nlohmann::json& mount = Member(j, "camera_in_robot", "camera_in_robot", file);
  if (!mount.is_object()) ThrowAt(file, 0, "camera_in_robot", "must be an object");
  info.robot_from_camera = RotationFromJson(
      Member(mount, "robot_from_camera", "camera_in_robot.robot_from_camera", file),
      "camera_in_robot.robot_from_camera", file);
  info.camera_height =
      FiniteNumber(Member(mount, "height", "camera_in_robot.height", file),
                   "camera_in_robot.height", file);

  info.frame_rate = FiniteNumber(Member(j, "frame_rate", "frame_rate", file), "frame_rate", file);
  if (!(info.frame_rate > 0)) ThrowAt(file, 0, "frame_rate", "must be > 0 Hz");

  const nlohmann::json& units = Member(j, "units", "units", file);
  if (!units.is_object()) ThrowAt(file, 0, "units", "must be an object");
  if (!units.contains("length") || units.at("length") != "m") ThrowAt(file, 0, "units.length", "must be \"m\"");
  if (!units.contains("angle") || units.at("angle") != "rad") ThrowAt(file, 0, "units.angle", "must be \"rad\"");

  if (j.contains("source")) {
    if (!j["source"].is_object()) ThrowAt(file, 0, "source", "must be an object");
    info.source = j["source"];
  }
  return info;
}

RecordingInfo ReadRecordingInfo(const fs::path& dir) {
  const fs::path path = dir / kInfoFile;
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowAt(dir.string(), 0, "", "not a folder (no recording here)");
  if (!fs::exists(path, ec)) ThrowAt(file, 1, "(document)", "missing: not a recording folder?");
  const std::string text = ReadFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    const long line =
        1 + long(std::count(text.begin(), text.begin() + long(std::min(byte, text.size())), '\n'));
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    ThrowAt(file, line, KeyBefore(text, byte), "malformed JSON: " + what);
  } catch (const nlohmann::json::exception& e) {
    // A number beyond double's range (out_of_range 406, "number overflow parsing '1e999'"): the
    // exception has no position; the number's text locates it.
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    const size_t quote = what.find('\'');
    const std::string number =
        quote == std::string::npos ? "" : what.substr(quote + 1, what.rfind('\'') - quote - 1);
    const size_t at = number.empty() ? std::string::npos : text.find(number);
    if (at == std::string::npos) ThrowAt(file, 0, "(document)", "malformed JSON: " + what);
    ThrowAt(file, 1 + long(std::count(text.begin(), text.begin() + long(at), '\n')), KeyBefore(text, at),
            "malformed JSON: " + what);
  }
  try {
    return RecordingInfo::FromJson(j, file);
  } catch (const Error& e) {
    if (e.line() > 0 || e.field().empty()) throw;
    ThrowAt(file, JsonKeyLine(text, e.field()), e.field(), e.detail());
  }
}

fs::path Recording::ImagePath(size_t index) const {
  SLOWMARK_CHECK(index < frames.size()) << "frame index " << index << " of " << frames.size();
  return dir / frames[index].image;
}

bool Recording::HasFrame(long frame) const {
  return std::any_of(frames.begin(), frames.end(), [frame](const FrameRecord& f) { return f.frame == frame; });
}

std::string FrameNotInRecording(long frame, const Recording& recording) {
  return "frame " + std::to_string(frame) + " is not in the recording " + recording.dir.string();
}

void CheckFramesInRecording(const std::vector<long>& frames, const std::string& file, const Recording& recording) {
  std::set<long> known;
  for (const FrameRecord& f : recording.frames) known.insert(f.frame);
  for (size_t i = 0; i < frames.size(); ++i)
    if (!known.count(frames[i])) ThrowAt(file, long(i) + 2, "frame", FrameNotInRecording(frames[i], recording));
}

cv::Mat Recording::LoadImage(size_t index) const {
  const fs::path path = ImagePath(index);
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty())
    ThrowAt(path.string(), 0, "", "image missing or unreadable (frame " +
                                      std::to_string(frames[index].frame) + ")");
  const cv::Size expected(info.camera.width, info.camera.height);
  if (image.size() != expected)
    ThrowAt(path.string(), 0, "",
            "image is " + SizeText(image.size()) + " but recording.json's camera is " +
                SizeText(expected));
  return image;
}

Recording ReadRecording(const fs::path& dir, const ReadRecordingOptions& options) {
  options.Check();
  Recording rec;
  rec.dir = dir;
  rec.info = ReadRecordingInfo(dir);
  ReadFrames(dir / kFramesFile, options, &rec);
  std::error_code ec;
  rec.has_truth_file = fs::exists(dir / kTruthFile, ec);
  if (rec.has_truth_file && options.check_truth) CheckTruthFrames(dir / kTruthFile, rec.frames);
  return rec;
}

// -----------------------------------------------------------------------------------------

void RecordingWriterOptions::Check() const {
  CheckOption(image_extension == ".jpg" || image_extension == ".png", "RecordingWriterOptions",
              "image_extension", "must be .jpg or .png", image_extension);
  CheckOption(jpeg_quality >= 1 && jpeg_quality <= 100, "RecordingWriterOptions",
              "jpeg_quality", "must be in 1..100", jpeg_quality);
}

RecordingWriter::RecordingWriter(const fs::path& dir, RecordingInfo info,
                                 RecordingWriterOptions options)
    : dir_(dir), info_(std::move(info)), options_(std::move(options)) {
  options_.Check();
  info_.camera.Check();
  if (info_.format_version != kRecordingFormatVersion)
    throw UsageError("RecordingWriter: format_version must be " +
                     std::to_string(kRecordingFormatVersion));
  if (!(info_.frame_rate > 0)) throw UsageError("RecordingWriter: frame_rate must be > 0");
  folder_ = std::make_unique<AtomicDirectory>(dir_, options_.overwrite);
  temp_dir_ = folder_->path();
}

RecordingWriter::~RecordingWriter() = default;  // folder_ removes the temporary folder

std::string RecordingWriter::WriteImage(long frame, const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw Error("RecordingWriter: frame " + std::to_string(frame) +
                ": image must be 8-bit with 1 or 3 channels");
  const cv::Size expected(info_.camera.width, info_.camera.height);
  if (image.size() != expected)
    throw Error("RecordingWriter: frame " + std::to_string(frame) + ": image is " +
                SizeText(image.size()) + " but the camera is " + SizeText(expected));
  char name[64];
  std::snprintf(name, sizeof(name), "images/%06ld%s", frame, options_.image_extension.c_str());
  WriteImageFile(name, image);
  return name;
}

std::string RecordingWriter::AddImageFile(long frame, const fs::path& source, bool link) {
  const cv::Size size = ImageFileSize(source);
  if (size.width <= 0 || size.height <= 0)
    ThrowAt(source.string(), 0, "", "image unreadable (missing, corrupt or not an image)");
  const cv::Size expected(info_.camera.width, info_.camera.height);
  if (size != expected)
    ThrowAt(source.string(), 0, "",
            "image is " + SizeText(size) + " but the camera is " + SizeText(expected));
  std::string extension = source.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  char name[64];
  std::snprintf(name, sizeof(name), "images/%06ld", frame);
  const std::string relative = name + extension;
  const fs::path target = temp_dir_ / relative;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fs::create_directories(target.parent_path());
  }
  std::error_code ec;
  if (link) {
    fs::create_hard_link(source, target, ec);
    if (ec)
      ThrowAt(source.string(), 0, "",
              "cannot hard-link into " + target.parent_path().string() + " (" + ec.message() +
                  "; links need one file system: copy instead)");
  } else {
    fs::copy_file(source, target, fs::copy_options::overwrite_existing, ec);
    if (ec)
      ThrowAt(source.string(), 0, "",
              "cannot copy to " + target.string() + " (" + ec.message() + ")");
  }
  return relative;
}

void RecordingWriter::WriteFile(const std::string& relative, const std::string& content) {
  const fs::path path = temp_dir_ / CheckedRelative(relative);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fs::create_directories(path.parent_path());
  }
  WriteFileAtomic(path, content);
}

void RecordingWriter::WriteImageFile(const std::string& relative, const cv::Mat& image) {
  const fs::path path = temp_dir_ / CheckedRelative(relative);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fs::create_directories(path.parent_path());
  }
  WriteImageAtomic(path, image, options_.jpeg_quality);
}

void RecordingWriter::Commit(const std::vector<FrameRecord>& frames, bool has_odometry,
                             bool has_zones) {
  SLOWMARK_CHECK(!committed_) << "RecordingWriter::Commit called twice";
  CheckFramesForCommit(frames, has_odometry, has_zones, temp_dir_);
  WriteFileAtomic(temp_dir_ / kFramesFile, FramesCsv(frames, has_odometry, has_zones));
  WriteFileAtomic(temp_dir_ / kInfoFile, info_.ToJson().dump(2) + "\n");
  folder_->Commit();
  committed_ = true;
}

}  // namespace slowmark
