#include "landmarks/landmark_spec.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/json_read.h"
#include "core/limits.h"

namespace slowmark {
namespace {

const std::set<std::string> kModes = {"box", "offset", "random", "auto"};

// Byte spans of the objects at depth 2 of a JSON text (the landmark objects of the array).
std::vector<std::pair<size_t, size_t>> ObjectSpans(const std::string& text) {
  std::vector<std::pair<size_t, size_t>> spans;
  int depth = 0;
  bool in_string = false;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '{' || c == '[') {
      if (++depth == 3 && c == '{') start = i;
    } else if (c == '}' || c == ']') {
      if (depth-- == 3 && c == '}') spans.push_back({start, i});
    }
  }
  return spans;
}

long LineAt(const std::string& text, size_t byte) {
  return 1 + long(std::count(text.begin(), text.begin() + long(std::min(byte, text.size())), '\n'));
}

// Line of `key` inside landmark object `index` (or of the object when the key is absent).
long FieldLine(const std::string& text, size_t index, const std::string& key) {
  const auto spans = ObjectSpans(text);
  if (index >= spans.size()) return 1;
  const size_t at = text.find("\"" + key + "\"", spans[index].first);
  if (at != std::string::npos && at < spans[index].second) return LineAt(text, at);
  return LineAt(text, spans[index].first);
}

template <typename T>
T Get(const nlohmann::json& object, const std::string& key, const std::string& file, const std::string& text,
      size_t index) {
  const std::string field = "landmarks[" + std::to_string(index) + "]." + key;
  if (!object.contains(key)) ThrowAt(file, FieldLine(text, index, key), field, "missing");
  try {
    return JsonGetExact<T>(object.at(key), file, FieldLine(text, index, key), field);
  } catch (const nlohmann::json::exception&) {
    ThrowAt(file, FieldLine(text, index, key), field, "wrong type (" + object.at(key).dump() + ")");
  }
}

// An integer field in [min, max], read exactly (0.5 or 2^32 are refused, never truncated).
int Int(const nlohmann::json& object, const std::string& key, const std::string& file, const std::string& text,
        size_t index, int min, int max) {
  return int(JsonInt(object, key, min, max, file, FieldLine(text, index, key),
                     "landmarks[" + std::to_string(index) + "]." + key));
}

std::pair<double, double> Pair(const nlohmann::json& object, const std::string& key, const std::string& file,
                               const std::string& text, size_t index) {
  const auto v = Get<std::vector<double>>(object, key, file, text, index);
  if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]))
    ThrowAt(file, FieldLine(text, index, key), "landmarks[" + std::to_string(index) + "]." + key,
            "must be two finite numbers");
  if (std::abs(v[0]) > kMaxAnchorUnits || std::abs(v[1]) > kMaxAnchorUnits)
    ThrowAt(file, FieldLine(text, index, key), "landmarks[" + std::to_string(index) + "]." + key,
            "out of range (each within +-" + FormatNumber(kMaxAnchorUnits) + " anchor-box units, got [" +
                FormatNumber(v[0]) + ", " + FormatNumber(v[1]) + "])");
  return {v[0], v[1]};
}

}  // namespace

Box LandmarkBox(const LandmarkSpec& spec, const Box& anchor, double panorama_width) {
  Box b;
  b.w = spec.width * anchor.w;
  b.h = spec.height * anchor.h;
  b.x = anchor.CenterX() + spec.offset_x * anchor.w - 0.5 * b.w;
  b.y = anchor.CenterY() + spec.offset_y * anchor.h - 0.5 * b.h;
  if (panorama_width > 0) b.x = WrapX(b.x, panorama_width);
  return b;
}

LandmarkSpec SpecFromBoxes(const Box& anchor, const Box& landmark, double panorama_width) {
  SLOWMARK_CHECK(anchor.w > 0 && anchor.h > 0) << "empty anchor box";
  const double cx =
      panorama_width > 0 ? UnwrapNear(landmark.CenterX(), anchor.CenterX(), panorama_width) : landmark.CenterX();
  LandmarkSpec s;
  s.offset_x = (cx - anchor.CenterX()) / anchor.w;
  s.offset_y = (landmark.CenterY() - anchor.CenterY()) / anchor.h;
  s.width = landmark.w / anchor.w;
  s.height = landmark.h / anchor.h;
  return s;
}

void CheckSpecRange(const LandmarkSpec& s) {
  const double m = kMaxAnchorUnits;
  if (!(std::abs(s.offset_x) <= m && std::abs(s.offset_y) <= m && s.width > 0 && s.width <= m && s.height > 0 &&
        s.height <= m))
    throw UsageError("landmark" + (s.id >= 0 ? " " + std::to_string(s.id) : std::string()) + ": offset [" +
                     FormatNumber(s.offset_x) + ", " + FormatNumber(s.offset_y) + "] and size [" +
                     FormatNumber(s.width) + ", " + FormatNumber(s.height) +
                     "] must lie within +-1000 anchor-box units (size > 0): the region is too far from or too "
                     "large for its anchor");
}

bool BoxInImage(const Box& box, int width, int height, bool panorama) {
  if (box.w <= 0 || box.h <= 0 || box.y < 0 || box.y + box.h > height) return false;
  if (panorama) return box.w <= width;
  return box.x >= 0 && box.x + box.w <= width;
}

nlohmann::json ToJson(const std::vector<LandmarkSpec>& specs) {
  nlohmann::json j;
  j["format"] = "slowmark-landmarks";
  j["format_version"] = kLandmarksFormatVersion;
  j["landmarks"] = nlohmann::json::array();
  for (const LandmarkSpec& s : specs) {
    nlohmann::json o = {{"id", s.id},
                        {"name", s.name},
                        {"anchor", s.anchor},
                        {"offset", {s.offset_x, s.offset_y}},
                        {"size", {s.width, s.height}},
                        {"mode", s.mode},
                        {"defined", s.defined}};
    if (s.geometry != "box") o["geometry"] = s.geometry;
    j["landmarks"].push_back(o);
  }
  return j;
}

std::string LandmarksJson(const std::vector<LandmarkSpec>& specs) { return ToJson(specs).dump(2) + "\n"; }

void WriteLandmarks(const std::filesystem::path& file, const std::vector<LandmarkSpec>& specs) {
  WriteFileAtomic(file, LandmarksJson(specs));
}

std::vector<LandmarkSpec> ReadLandmarks(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = ReadFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    ThrowAt(file, LineAt(text, e.byte > 0 ? e.byte - 1 : 0), "(document)", "malformed JSON");
  } catch (const nlohmann::json::exception& e) {  // a number beyond double's range (out_of_range 406)
    ThrowAt(file, 0, "(document)", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j.at("format") != "slowmark-landmarks")
    ThrowAt(file, 1, "format", "not a landmarks.json (expected \"format\": \"slowmark-landmarks\")");
  if (!j.contains("format_version") || !j["format_version"].is_number_integer() ||
      JsonInt(j, "format_version", 0, 1000000, file, 1) != kLandmarksFormatVersion)
    ThrowAt(file, 1, "format_version", "must be " + std::to_string(kLandmarksFormatVersion));
  if (!j.contains("landmarks") || !j["landmarks"].is_array()) ThrowAt(file, 1, "landmarks", "missing array");
  std::vector<LandmarkSpec> specs;
  std::set<int> ids;
  for (size_t i = 0; i < j["landmarks"].size(); ++i) {
    const nlohmann::json& o = j["landmarks"][i];
    if (!o.is_object()) ThrowAt(file, 1, "landmarks[" + std::to_string(i) + "]", "must be an object");
    LandmarkSpec s;
    const std::string prefix = "landmarks[" + std::to_string(i) + "].";
    s.id = Int(o, "id", file, text, i, 0, std::numeric_limits<int>::max());
    if (!ids.insert(s.id).second)
      ThrowAt(file, FieldLine(text, i, "id"), prefix + "id", "duplicate landmark id " + std::to_string(s.id));
    s.name = o.contains("name") ? Get<std::string>(o, "name", file, text, i) : "";
    s.anchor = Int(o, "anchor", file, text, i, 0, std::numeric_limits<int>::max());
    std::tie(s.offset_x, s.offset_y) = Pair(o, "offset", file, text, i);
    std::tie(s.width, s.height) = Pair(o, "size", file, text, i);
    if (s.width <= 0 || s.height <= 0)
      ThrowAt(file, FieldLine(text, i, "size"), prefix + "size", "must be > 0 (anchor-box units)");
    s.mode = o.contains("mode") ? Get<std::string>(o, "mode", file, text, i) : "box";
    if (!kModes.count(s.mode))
      ThrowAt(file, FieldLine(text, i, "mode"), prefix + "mode", "must be box, offset, random or auto");
    s.geometry = o.contains("geometry") ? Get<std::string>(o, "geometry", file, text, i) : "box";
    if (s.geometry != "box" && s.geometry != "wall")
      ThrowAt(file, FieldLine(text, i, "geometry"), prefix + "geometry", "must be box or wall");
    if (o.contains("defined")) s.defined = o["defined"];
    specs.push_back(s);
  }
  return specs;
}

}  // namespace slowmark
