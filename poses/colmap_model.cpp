#include "poses/colmap_model.h"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

const ColmapCameraModelInfo kCameraModels[] = {
    {0, "SIMPLE_PINHOLE", 3}, {1, "PINHOLE", 4},         {2, "SIMPLE_RADIAL", 4},
    {3, "RADIAL", 5},         {4, "OPENCV", 8},          {5, "OPENCV_FISHEYE", 8},
    {6, "FULL_OPENCV", 12},   {7, "FOV", 5},             {8, "SIMPLE_RADIAL_FISHEYE", 4},
    {9, "RADIAL_FISHEYE", 5}, {10, "THIN_PRISM_FISHEYE", 12},
};

// ---------------------------------------------------------------------------------------
// Where a record came from: a text line or a byte offset in a binary file.

struct Location {
  std::string file;
  long line = 0;       // text: 1-based line
  long long byte = -1; // binary: offset of the field, or -1
};

[[noreturn]] void Fail(const Location& at, const std::string& field, const std::string& message) {
  if (at.byte >= 0) throw Error(at.file + ": byte " + std::to_string(at.byte), 0, field, message);
  ThrowAt(at.file, at.line, field, message);
}

template <typename Map, typename Value>
void InsertUnique(Map* map, typename Map::key_type id, Value&& value, const Location& at,
                  const std::string& field) {
  if (!map->emplace(id, std::forward<Value>(value)).second)
    Fail(at, field, "duplicate id " + std::to_string(id));
}

void CheckCamera(const ColmapCamera& camera, const Location& at) {
  const auto info = FindColmapCameraModel(camera.model);
  if (!info) Fail(at, "model", "unknown camera model '" + camera.model + "'");
  if (static_cast<int>(camera.params.size()) != info->num_params)
    Fail(at, "params",
         camera.model + " needs " + std::to_string(info->num_params) + " parameters, got " +
             std::to_string(camera.params.size()));
  if (camera.width <= 0 || camera.height <= 0) Fail(at, "width", "image size must be positive");
}

void CheckImageCamera(const ColmapImage& image, const std::map<uint32_t, ColmapCamera>* cameras,
                      const Location& at) {
  if (cameras && !cameras->count(image.camera_id))
    Fail(at, "camera_id",
         "image " + std::to_string(image.image_id) + " names camera " +
             std::to_string(image.camera_id) + ", which is not in the cameras file");
}

void CheckTrack(const ColmapPoint3D& point, const std::map<uint32_t, ColmapImage>* images,
                const Location& at) {
  if (!images) return;
  for (const auto& [image_id, index] : point.track) {
    const auto it = images->find(image_id);
    if (it == images->end())
      Fail(at, "track", "point " + std::to_string(point.point3d_id) + " names image " +
                            std::to_string(image_id) + ", which is not in the images file");
    if (index >= it->second.points2d.size())
      Fail(at, "track",
           "point " + std::to_string(point.point3d_id) + " names keypoint " +
               std::to_string(index) + " of image " + std::to_string(image_id) + ", which has " +
               std::to_string(it->second.points2d.size()));
  }
}

Eigen::Quaterniond NormalizedRotation(double w, double x, double y, double z, const Location& at) {
  Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(norm > 1e-12)) Fail(at, "qvec", "the rotation quaternion is zero");
  // A unit quaternion is kept bit-exact (text round trips); others are normalized.
  if (std::abs(norm - 1.0) > 1e-12) q.coeffs() /= norm;
  return q;
}

// ---------------------------------------------------------------------------------------
// Text: lines, tokens, numbers.

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r\n") - begin + 1);
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(Trim(line));
  return lines;
}

bool IsSkipped(const std::string& line) { return line.empty() || line[0] == '#'; }

// Splits off the first `count` whitespace-separated tokens; `rest` gets the trimmed remainder.
std::vector<std::string> Tokens(const std::string& line, size_t count = SIZE_MAX,
                                std::string* rest = nullptr) {
  std::vector<std::string> tokens;
  size_t pos = 0;
  while (tokens.size() < count) {
    const size_t begin = line.find_first_not_of(" \t", pos);
    if (begin == std::string::npos) {
      pos = line.size();
      break;
    }
    pos = std::min(line.find_first_of(" \t", begin), line.size());
    tokens.push_back(line.substr(begin, pos - begin));
  }
  if (rest) *rest = Trim(line.substr(pos));
  return tokens;
}

template <typename T>
T ParseInteger(const std::string& token, T min, T max, const Location& at, const std::string& field) {
  T value{};
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  if (result.ec == std::errc::result_out_of_range) Fail(at, field, "'" + token + "' out of range");
  if (result.ec != std::errc() || result.ptr != end)
    Fail(at, field, "'" + token + "' is not an integer");
  if (value < min || value > max) Fail(at, field, "'" + token + "' out of range");
  return value;
}

uint32_t ParseU32(const std::string& token, const Location& at, const std::string& field) {
  return ParseInteger<uint32_t>(token, 0, UINT32_MAX, at, field);
}

double ParseDouble(const std::string& token, const Location& at, const std::string& field) {
  double value = 0;
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end)
    Fail(at, field, "'" + token + "' is not a number");
  if (!std::isfinite(value)) Fail(at, field, "'" + token + "' is not finite");
  return value;
}

void NeedTokens(const std::vector<std::string>& tokens, size_t count, const Location& at,
                const std::string& what) {
  if (tokens.size() < count)
    Fail(at, "", "expected at least " + std::to_string(count) + " fields (" + what + "), got " +
                     std::to_string(tokens.size()));
}

ColmapCamera ParseCameraLine(const std::string& line, const Location& at) {
  const auto t = Tokens(line);
  NeedTokens(t, 4, at, "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
  ColmapCamera camera;
  camera.camera_id = ParseU32(t[0], at, "camera_id");
  camera.model = t[1];
  if (!FindColmapCameraModel(camera.model))
    Fail(at, "model", "unknown camera model '" + camera.model + "'");
  camera.width = ParseInteger<int>(t[2], 1, INT_MAX, at, "width");
  camera.height = ParseInteger<int>(t[3], 1, INT_MAX, at, "height");
  for (size_t i = 4; i < t.size(); ++i)
    camera.params.push_back(ParseDouble(t[i], at, "params[" + std::to_string(i - 4) + "]"));
  CheckCamera(camera, at);
  return camera;
}

void ParseImageHeader(const std::string& line, const Location& at, ColmapImage* image) {
  std::string name;
  const auto t = Tokens(line, 9, &name);
  NeedTokens(t, 9, at, "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
  image->image_id = ParseU32(t[0], at, "image_id");
  const char* const q_fields[] = {"qw", "qx", "qy", "qz"};
  double q[4];
  for (int i = 0; i < 4; ++i) q[i] = ParseDouble(t[1 + i], at, q_fields[i]);
  image->camera_from_world_rotation = NormalizedRotation(q[0], q[1], q[2], q[3], at);
  const char* const t_fields[] = {"tx", "ty", "tz"};
  for (int i = 0; i < 3; ++i)
    image->camera_from_world_translation[i] = ParseDouble(t[5 + i], at, t_fields[i]);
  image->camera_id = ParseU32(t[8], at, "camera_id");
  if (name.empty()) Fail(at, "name", "missing");
  image->name = name;
}

void ParseImagePoints(const std::string& line, const Location& at, ColmapImage* image) {
  const auto t = Tokens(line);
  if (t.size() % 3 != 0)
    Fail(at, "points2d",
         "expected triples (x, y, point3d_id), got " + std::to_string(t.size()) + " fields");
  for (size_t i = 0; i < t.size(); i += 3) {
    const std::string field = "points2d[" + std::to_string(i / 3) + "]";
    image->points2d.emplace_back(ParseDouble(t[i], at, field + ".x"),
                                 ParseDouble(t[i + 1], at, field + ".y"));
    image->point3d_ids.push_back(
        ParseInteger<int64_t>(t[i + 2], -1, INT64_MAX, at, field + ".point3d_id"));
  }
}

ColmapPoint3D ParsePointLine(const std::string& line, const Location& at) {
  const auto t = Tokens(line);
  NeedTokens(t, 8, at, "POINT3D_ID X Y Z R G B ERROR TRACK[]");
  ColmapPoint3D point;
  point.point3d_id = ParseInteger<uint64_t>(t[0], 0, INT64_MAX, at, "point3d_id");
  const char* const xyz_fields[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) point.xyz[i] = ParseDouble(t[1 + i], at, xyz_fields[i]);
  const char* const rgb_fields[] = {"r", "g", "b"};
  for (int i = 0; i < 3; ++i)
    point.rgb[i] = static_cast<uint8_t>(ParseInteger<int>(t[4 + i], 0, 255, at, rgb_fields[i]));
  point.error = ParseDouble(t[7], at, "error");
  if ((t.size() - 8) % 2 != 0)
    Fail(at, "track", "expected pairs (image_id, point2d_idx), got " +
                          std::to_string(t.size() - 8) + " fields");
  for (size_t i = 8; i < t.size(); i += 2) {
    const std::string field = "track[" + std::to_string((i - 8) / 2) + "]";
    point.track.emplace_back(ParseU32(t[i], at, field + ".image_id"),
                             ParseU32(t[i + 1], at, field + ".point2d_idx"));
  }
  return point;
}

// ---------------------------------------------------------------------------------------
// Binary: a bounds-checked little-endian cursor over the whole file.

class ByteReader {
 public:
  explicit ByteReader(const fs::path& file) : file_(file.string()), data_(ReadFile(file)) {}

  Location Here() const { return {file_, 0, static_cast<long long>(pos_)}; }
  const std::string& file() const { return file_; }

  uint64_t Unsigned(size_t bytes, const std::string& field) {
    Need(bytes, field);
    uint64_t value = 0;
    for (size_t i = 0; i < bytes; ++i)
      value |= static_cast<uint64_t>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    pos_ += bytes;
    return value;
  }
  uint32_t U32(const std::string& field) { return static_cast<uint32_t>(Unsigned(4, field)); }
  uint64_t U64(const std::string& field) { return Unsigned(8, field); }
  uint8_t U8(const std::string& field) { return static_cast<uint8_t>(Unsigned(1, field)); }
  int32_t I32(const std::string& field) {
    const uint32_t bits = U32(field);
    int32_t value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  double Finite(const std::string& field) {
    const Location at = Here();
    const uint64_t bits = U64(field);
    double value;
    std::memcpy(&value, &bits, sizeof value);
    if (!std::isfinite(value)) Fail(at, field, "not finite");
    return value;
  }
  // A NUL-terminated string.
  std::string CString(const std::string& field) {
    const size_t end = data_.find('\0', pos_);
    if (end == std::string::npos) Fail(Here(), field, "truncated (no terminating NUL)");
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  // A record count, checked against the bytes left (each record needs at least
  // `min_record_bytes`) before the caller allocates anything from it.
  size_t Count(const std::string& field, size_t min_record_bytes) {
    const Location at = Here();
    const uint64_t count = U64(field);
    const size_t left = data_.size() - pos_;
    if (count > left / min_record_bytes)
      Fail(at, field, "truncated: " + std::to_string(count) + " records need at least " +
                          (count > SIZE_MAX / min_record_bytes
                               ? std::string("more")
                               : std::to_string(count * min_record_bytes)) +
                          " bytes, " + std::to_string(left) + " left");
    return static_cast<size_t>(count);
  }
  void ExpectEnd() const {
    if (pos_ != data_.size())
      Fail(Here(), "", std::to_string(data_.size() - pos_) + " unexpected bytes after the last record");
  }

 private:
  void Need(size_t bytes, const std::string& field) const {
    if (data_.size() - pos_ < bytes) Fail(Here(), field, "truncated");
  }

  std::string file_;
  std::string data_;
  size_t pos_ = 0;
};

ColmapCamera ReadCameraRecord(ByteReader* in) {
  const Location at = in->Here();
  ColmapCamera camera;
  camera.camera_id = in->U32("camera_id");
  const Location model_at = in->Here();
  const int32_t model_id = in->I32("model_id");
  const auto info = FindColmapCameraModel(model_id);
  if (!info) Fail(model_at, "model_id", "unknown camera model id " + std::to_string(model_id));
  camera.model = info->name;
  const Location size_at = in->Here();
  const uint64_t width = in->U64("width");
  const uint64_t height = in->U64("height");
  if (width < 1 || height < 1 || width > INT_MAX || height > INT_MAX)
    Fail(size_at, "width", "image size out of range");
  camera.width = static_cast<int>(width);
  camera.height = static_cast<int>(height);
  for (int i = 0; i < info->num_params; ++i)
    camera.params.push_back(in->Finite("params[" + std::to_string(i) + "]"));
  CheckCamera(camera, at);
  return camera;
}

ColmapImage ReadImageRecord(ByteReader* in) {
  ColmapImage image;
  image.image_id = in->U32("image_id");
  const Location q_at = in->Here();
  const double w = in->Finite("qw"), x = in->Finite("qx"), y = in->Finite("qy");
  const double z = in->Finite("qz");
  image.camera_from_world_rotation = NormalizedRotation(w, x, y, z, q_at);
  image.camera_from_world_translation.x() = in->Finite("tx");
  image.camera_from_world_translation.y() = in->Finite("ty");
  image.camera_from_world_translation.z() = in->Finite("tz");
  image.camera_id = in->U32("camera_id");
  const Location name_at = in->Here();
  image.name = in->CString("name");
  if (image.name.empty()) Fail(name_at, "name", "empty");
  const size_t count = in->Count("num_points2d", 24);
  image.points2d.reserve(count);
  image.point3d_ids.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const std::string field = "points2d[" + std::to_string(i) + "]";
    const double px = in->Finite(field + ".x");
    image.points2d.emplace_back(px, in->Finite(field + ".y"));
    const Location id_at = in->Here();
    const uint64_t id = in->U64(field + ".point3d_id");
    if (id != UINT64_MAX && id > static_cast<uint64_t>(INT64_MAX))
      Fail(id_at, field + ".point3d_id", "out of range");
    image.point3d_ids.push_back(id == UINT64_MAX ? -1 : static_cast<int64_t>(id));
  }
  return image;
}

ColmapPoint3D ReadPointRecord(ByteReader* in) {
  ColmapPoint3D point;
  const Location id_at = in->Here();
  point.point3d_id = in->U64("point3d_id");
  if (point.point3d_id > static_cast<uint64_t>(INT64_MAX)) Fail(id_at, "point3d_id", "out of range");
  point.xyz.x() = in->Finite("x");
  point.xyz.y() = in->Finite("y");
  point.xyz.z() = in->Finite("z");
  point.rgb[0] = in->U8("r");
  point.rgb[1] = in->U8("g");
  point.rgb[2] = in->U8("b");
  point.error = in->Finite("error");
  const size_t length = in->Count("track_length", 8);
  point.track.reserve(length);
  for (size_t i = 0; i < length; ++i) {
    const std::string field = "track[" + std::to_string(i) + "]";
    const uint32_t image_id = in->U32(field + ".image_id");
    point.track.emplace_back(image_id, in->U32(field + ".point2d_idx"));
  }
  return point;
}

// Every keypoint's 3D point exists (checked once all three files are read).
void CheckImagePoints(const ColmapModel& model, const std::string& images_file) {
  for (const auto& [image_id, image] : model.images)
    for (size_t i = 0; i < image.point3d_ids.size(); ++i) {
      const int64_t id = image.point3d_ids[i];
      if (id >= 0 && !model.points.count(static_cast<uint64_t>(id)))
        throw Error(images_file, 0, "point3d_ids",
                    "image " + std::to_string(image_id) + " ('" + image.name + "') keypoint " +
                        std::to_string(i) + " names point " + std::to_string(id) +
                        ", which is not in the points3D file");
    }
}

// ---------------------------------------------------------------------------------------
// Text output.

std::string Number(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  return std::string(buffer, result.ptr);
}

void CheckWritableName(const ColmapImage& image) {
  if (image.name.empty() || image.name.find_first_of("\r\n") != std::string::npos ||
      Trim(image.name) != image.name)
    throw Error("image " + std::to_string(image.image_id) + ": name '" + image.name +
                "' cannot be written to images.txt (empty, a line break, or surrounding spaces)");
}

std::string CamerasText(const ColmapModel& model) {
  std::ostringstream out;
  out << "# Camera list with one line of data per camera:\n"
      << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, camera] : model.cameras) {
    CheckCamera(camera, {"cameras.txt (writing camera " + std::to_string(id) + ")"});
    out << id << ' ' << camera.model << ' ' << camera.width << ' ' << camera.height;
    for (const double p : camera.params) out << ' ' << Number(p);
    out << '\n';
  }
  return out.str();
}

std::string ImagesText(const ColmapModel& model) {
  std::ostringstream out;
  out << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << model.images.size() << "\n";
  for (const auto& [id, image] : model.images) {
    CheckWritableName(image);
    SLOWMARK_CHECK(image.points2d.size() == image.point3d_ids.size()) << "image " << id;
    const Eigen::Quaterniond& q = image.camera_from_world_rotation;
    const Eigen::Vector3d& t = image.camera_from_world_translation;
    out << id << ' ' << Number(q.w()) << ' ' << Number(q.x()) << ' ' << Number(q.y()) << ' '
        << Number(q.z()) << ' ' << Number(t.x()) << ' ' << Number(t.y()) << ' ' << Number(t.z())
        << ' ' << image.camera_id << ' ' << image.name << '\n';
    for (size_t i = 0; i < image.points2d.size(); ++i)
      out << (i ? " " : "") << Number(image.points2d[i].x()) << ' '
          << Number(image.points2d[i].y()) << ' ' << image.point3d_ids[i];
    out << '\n';
  }
  return out.str();
}

std::string PointsText(const ColmapModel& model) {
  std::ostringstream out;
  out << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << model.points.size() << "\n";
  for (const auto& [id, point] : model.points) {
    out << id << ' ' << Number(point.xyz.x()) << ' ' << Number(point.xyz.y()) << ' '
        << Number(point.xyz.z()) << ' ' << int(point.rgb[0]) << ' ' << int(point.rgb[1]) << ' '
        << int(point.rgb[2]) << ' ' << Number(point.error);
    for (const auto& [image_id, index] : point.track) out << ' ' << image_id << ' ' << index;
    out << '\n';
  }
  return out.str();
}

}  // namespace

// ---------------------------------------------------------------------------------------

std::optional<ColmapCameraModelInfo> FindColmapCameraModel(int id) {
  for (const auto& info : kCameraModels)
    if (info.id == id) return info;
  return std::nullopt;
}

std::optional<ColmapCameraModelInfo> FindColmapCameraModel(const std::string& name) {
  for (const auto& info : kCameraModels)
    if (name == info.name) return info;
  return std::nullopt;
}

Eigen::Vector3d ColmapImage::CenterInWorld() const {
  return -(WorldFromCameraRotation() * camera_from_world_translation);
}

Eigen::Matrix3d ColmapImage::WorldFromCameraRotation() const {
  return camera_from_world_rotation.toRotationMatrix().transpose();
}

Eigen::Vector3d ColmapImage::PointInCamera(const Eigen::Vector3d& point_in_world) const {
  return camera_from_world_rotation * point_in_world + camera_from_world_translation;
}

std::map<uint32_t, ColmapCamera> ReadCamerasText(const fs::path& file) {
  const auto lines = SplitLines(ReadFile(file));
  std::map<uint32_t, ColmapCamera> cameras;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (IsSkipped(lines[i])) continue;
    const Location at{file.string(), static_cast<long>(i + 1)};
    ColmapCamera camera = ParseCameraLine(lines[i], at);
    InsertUnique(&cameras, camera.camera_id, std::move(camera), at, "camera_id");
  }
  return cameras;
}

std::map<uint32_t, ColmapImage> ReadImagesText(const fs::path& file,
                                               const std::map<uint32_t, ColmapCamera>* cameras) {
  const auto lines = SplitLines(ReadFile(file));
  std::map<uint32_t, ColmapImage> images;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (IsSkipped(lines[i])) continue;
    const Location at{file.string(), static_cast<long>(i + 1)};
    ColmapImage image;
    ParseImageHeader(lines[i], at, &image);
    CheckImageCamera(image, cameras, at);
    if (i + 1 >= lines.size())
      Fail(at, "points2d", "missing the POINTS2D line (each image has two lines)");
    ++i;
    ParseImagePoints(lines[i], {file.string(), static_cast<long>(i + 1)}, &image);
    InsertUnique(&images, image.image_id, std::move(image), at, "image_id");
  }
  return images;
}

std::map<uint64_t, ColmapPoint3D> ReadPoints3DText(const fs::path& file,
                                                   const std::map<uint32_t, ColmapImage>* images) {
  const auto lines = SplitLines(ReadFile(file));
  std::map<uint64_t, ColmapPoint3D> points;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (IsSkipped(lines[i])) continue;
    const Location at{file.string(), static_cast<long>(i + 1)};
    ColmapPoint3D point = ParsePointLine(lines[i], at);
    CheckTrack(point, images, at);
    InsertUnique(&points, point.point3d_id, std::move(point), at, "point3d_id");
  }
  return points;
}

std::map<uint32_t, ColmapCamera> ReadCamerasBinary(const fs::path& file) {
  ByteReader in(file);
  std::map<uint32_t, ColmapCamera> cameras;
  const size_t count = in.Count("num_cameras", 24 + 3 * 8);
  for (size_t i = 0; i < count; ++i) {
    const Location at = in.Here();
    ColmapCamera camera = ReadCameraRecord(&in);
    InsertUnique(&cameras, camera.camera_id, std::move(camera), at, "camera_id");
  }
  in.ExpectEnd();
  return cameras;
}

std::map<uint32_t, ColmapImage> ReadImagesBinary(const fs::path& file,
                                                 const std::map<uint32_t, ColmapCamera>* cameras) {
  ByteReader in(file);
  std::map<uint32_t, ColmapImage> images;
  const size_t count = in.Count("num_reg_images", 4 + 7 * 8 + 4 + 2 + 8);
  for (size_t i = 0; i < count; ++i) {
    const Location at = in.Here();
    ColmapImage image = ReadImageRecord(&in);
    CheckImageCamera(image, cameras, at);
    InsertUnique(&images, image.image_id, std::move(image), at, "image_id");
  }
  in.ExpectEnd();
  return images;
}

std::map<uint64_t, ColmapPoint3D> ReadPoints3DBinary(const fs::path& file,
                                                     const std::map<uint32_t, ColmapImage>* images) {
  ByteReader in(file);
  std::map<uint64_t, ColmapPoint3D> points;
  const size_t count = in.Count("num_points3d", 8 + 3 * 8 + 3 + 8 + 8);
  for (size_t i = 0; i < count; ++i) {
    const Location at = in.Here();
    ColmapPoint3D point = ReadPointRecord(&in);
    CheckTrack(point, images, at);
    InsertUnique(&points, point.point3d_id, std::move(point), at, "point3d_id");
  }
  in.ExpectEnd();
  return points;
}

ColmapModel ReadColmapModel(const fs::path& dir) {
  const auto complete = [&](const char* ext) {
    for (const char* stem : {"cameras", "images", "points3D"})
      if (!fs::is_regular_file(dir / (std::string(stem) + ext))) return false;
    return true;
  };
  const bool binary = complete(".bin");
  if (!binary && !complete(".txt"))
    throw Error(dir.string() + ": not a COLMAP sparse model (needs cameras, images and points3D, "
                               "all .bin or all .txt)");
  const std::string ext = binary ? ".bin" : ".txt";
  ColmapModel model;
  const fs::path images_file = dir / ("images" + ext);
  model.cameras = binary ? ReadCamerasBinary(dir / "cameras.bin") : ReadCamerasText(dir / "cameras.txt");
  model.images = binary ? ReadImagesBinary(images_file, &model.cameras)
                        : ReadImagesText(images_file, &model.cameras);
  model.points = binary ? ReadPoints3DBinary(dir / "points3D.bin", &model.images)
                        : ReadPoints3DText(dir / "points3D.txt", &model.images);
  CheckImagePoints(model, images_file.string());
  return model;
}

void WriteColmapModelText(const ColmapModel& model, const fs::path& dir) {
  const std::string cameras = CamerasText(model);
  const std::string images = ImagesText(model);
  const std::string points = PointsText(model);
  WriteFileAtomic(dir / "cameras.txt", cameras);
  WriteFileAtomic(dir / "images.txt", images);
  WriteFileAtomic(dir / "points3D.txt", points);
}

}  // namespace slowmark
