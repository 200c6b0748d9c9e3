#include "landmarks/labels.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/box_rows.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"
#include "landmarks/landmark_region.h"

namespace slowmark {

std::string LabelReport::BriefReport() const {
  std::ostringstream out;
  for (size_t k = 0; k < landmarks.size(); ++k)
    out << "landmark " << landmarks[k] << ": " << labels[k] << " labels (anchor known in " << anchor_frames[k]
        << " frames, region outside the image in " << outside[k] << ")\n";
  return out.str();
}
namespace {
const std::vector<std::string> kLabelColumns = {"frame", "landmark", "x", "y", "w", "h", "source"};

void CheckLabelHeader(const CsvReader& csv) { CheckBoxRowHeader(csv, kLabelColumns, kLabelColumns.size()); }

bool Before(const LabelRow& a, const LabelRow& b) { return BoxRowBefore(a.frame, a.landmark, b.frame, b.landmark); }

// The parts of a box inside [0, width): one box, or two when it crosses the seam.
std::vector<Box> SplitAtSeam(const Box& b, double width) {
  if (b.x + b.w <= width) return {b};
  return {{b.x, b.y, width - b.x, b.h}, {0, b.y, b.x + b.w - width, b.h}};
}
}  // namespace

std::vector<LabelRow> GenerateLabels(const Recording& recording, const std::vector<AnchorRow>& anchors,
                                     const std::vector<LandmarkSpec>& specs, LabelReport* report) {
  const CameraModel& camera = recording.info.camera;
  const bool panorama = camera.type == CameraModelType::kPanorama;
  std::set<long> frames;
  for (const FrameRecord& f : recording.frames) frames.insert(f.frame);
  std::map<int, std::vector<const AnchorRow*>> by_id;
  for (const AnchorRow& a : anchors) {
    if (!frames.count(a.frame))
      throw Error("anchors: frame " + std::to_string(a.frame) + " (anchor " + std::to_string(a.id) +
                  ") is not in the recording " + recording.dir.string());
    by_id[a.id].push_back(&a);
  }
  const AnchorCorners corners(anchors);
  LabelReport r;
  std::vector<LabelRow> labels;
  for (const LandmarkSpec& spec : specs) {
    const auto it = by_id.find(spec.anchor);
    if (it == by_id.end())
      throw Error("landmark " + std::to_string(spec.id) + ": unknown anchor id " + std::to_string(spec.anchor) +
                  " (anchors.csv has no row for it)");
    long count = 0, outside = 0;
    for (const AnchorRow* a : it->second) {
      const std::optional<Box> region = LandmarkBoxInFrame(spec, *a, corners, camera);
      if (!region || !BoxInImage(*region, camera.width, camera.height, panorama)) {
        ++outside;
        continue;
      }
      labels.push_back({a->frame, spec.id, *region, a->source});
      ++count;
    }
    if (count == 0)
      throw Error("landmark " + std::to_string(spec.id) + ": its region falls outside the image in every one of the " +
                  std::to_string(it->second.size()) + " frames where anchor " + std::to_string(spec.anchor) +
                  " is known (offset or size too large?)");
    r.landmarks.push_back(spec.id);
    r.labels.push_back(count);
    r.anchor_frames.push_back(long(it->second.size()));
    r.outside.push_back(outside);
  }
  std::stable_sort(labels.begin(), labels.end(), Before);
  if (report) *report = r;
  return labels;
}

std::string LabelsCsv(std::vector<LabelRow> rows) {
  std::stable_sort(rows.begin(), rows.end(), Before);
  CsvWriter csv(kLabelColumns);
  for (const LabelRow& r : rows) {
    std::vector<std::string> fields = BoxRowFields(r.frame, r.landmark, r.box);
    fields.push_back(ToString(r.source));
    csv.AddRow(fields);
  }
  return csv.str();
}

void WriteLabels(const std::filesystem::path& file, const std::vector<LabelRow>& rows) {
  WriteFileAtomic(file, LabelsCsv(rows));
}

std::vector<LabelRow> ReadLabels(const std::filesystem::path& file) {
  const CsvReader csv(file, CheckLabelHeader);
  std::vector<LabelRow> rows;
  for (size_t row = 0; row < csv.rows(); ++row) {
    const BoxRow b = ParseBoxRow(csv, row);
    LabelRow l{b.frame, b.id, b.box};
    const std::string& source = csv.Field(row, 6);
    if (source == "detector") l.source = AnchorSource::kDetector;
    else if (source == "tracker") l.source = AnchorSource::kTracker;
    else if (source == "odometry") l.source = AnchorSource::kOdometry;
    else csv.Fail(row, 6, "must be 'detector', 'tracker' or 'odometry' (got '" + source + "')");
    if (!rows.empty()) CheckBoxRowOrder(csv, row, {rows.back().frame, rows.back().landmark, {}}, b, "landmark");
    rows.push_back(l);
  }
  return rows;
}

void CheckLabelFrames(const std::vector<LabelRow>& labels, const std::filesystem::path& labels_file,
                      const Recording& recording) {
  std::vector<long> frames;
  for (const LabelRow& l : labels) frames.push_back(l.frame);
  CheckFramesInRecording(frames, labels_file.string(), recording);
}

void ExportYolo(const Recording& recording, const std::vector<LabelRow>& labels,
                const std::vector<LandmarkSpec>& specs, const std::filesystem::path& dir) {
  const double width = recording.info.camera.width, height = recording.info.camera.height;
  std::map<int, int> class_of;
  std::string classes;
  for (size_t k = 0; k < specs.size(); ++k) {
    class_of[specs[k].id] = int(k);
    classes += (specs[k].name.empty() ? "landmark_" + std::to_string(specs[k].id) : specs[k].name) + "\n";
  }
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<long, std::string> per_frame;
  for (const LabelRow& l : labels) {
    const auto c = class_of.find(l.landmark);
    if (c == class_of.end()) throw Error("labels: landmark " + std::to_string(l.landmark) + " is not in landmarks.json");
    for (const Box& b : SplitAtSeam(l.box, width)) {
      char line[160];
      std::snprintf(line, sizeof(line), "%d %.6f %.6f %.6f %.6f\n", c->second, b.CenterX() / width,
                    b.CenterY() / height, b.w / width, b.h / height);
      per_frame[l.frame] += line;
    }
  }
  AtomicDirectory folder(dir, true);
  std::string images;
  for (const auto& [frame, text] : per_frame) {
    const auto idx = index_of.find(frame);
    if (idx == index_of.end()) throw Error("labels: frame " + std::to_string(frame) + " is not in the recording");
    const std::filesystem::path image = recording.ImagePath(idx->second);
    WriteFileAtomic(folder.path() / "labels" / (image.stem().string() + ".txt"), text);
    images += std::filesystem::absolute(image).lexically_normal().string() + "\n";
  }
  WriteFileAtomic(folder.path() / "classes.txt", classes);
  WriteFileAtomic(folder.path() / "images.txt", images);
  folder.Commit();
}

void ExportCoco(const Recording& recording, const std::vector<LabelRow>& labels,
                const std::vector<LandmarkSpec>& specs, const std::filesystem::path& file) {
  const double width = recording.info.camera.width;
  nlohmann::json j;
  j["info"] = {{"description", "slowmark landmark labels"}, {"recording", recording.dir.string()}};
  j["categories"] = nlohmann::json::array();
  std::set<int> known;
  for (const LandmarkSpec& s : specs) {
    j["categories"].push_back({{"id", s.id}, {"name", s.name.empty() ? "landmark_" + std::to_string(s.id) : s.name}});
    known.insert(s.id);
  }
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::set<long> frames;
  j["annotations"] = nlohmann::json::array();
  long next_id = 1;
  for (const LabelRow& l : labels) {
    if (!known.count(l.landmark)) throw Error("labels: landmark " + std::to_string(l.landmark) + " is not in landmarks.json");
    if (!index_of.count(l.frame)) throw Error("labels: frame " + std::to_string(l.frame) + " is not in the recording");
    frames.insert(l.frame);
    for (const Box& b : SplitAtSeam(l.box, width))
      j["annotations"].push_back({{"id", next_id++}, {"image_id", l.frame}, {"category_id", l.landmark},
                                  {"bbox", {b.x, b.y, b.w, b.h}}, {"area", b.Area()}, {"iscrowd", 0}});
  }
  j["images"] = nlohmann::json::array();
  for (long f : frames)
    j["images"].push_back({{"id", f}, {"file_name", recording.frames[index_of[f]].image},
                           {"width", recording.info.camera.width}, {"height", recording.info.camera.height}});
  WriteFileAtomic(file, j.dump(1) + "\n");
}

}  // namespace slowmark
