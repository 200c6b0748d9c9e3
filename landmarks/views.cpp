#include "landmarks/views.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel_for.h"
#include "core/limits.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/memory_budget.h"
#include "core/json_read.h"
#include "core/image_crop.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/model_folder.h"
#include "core/typed_arrays.h"

namespace slowmark {
namespace {
constexpr const char* kFormat = "slowmark-landmark-views";

std::string FileOf(int landmark) { return "landmark_" + std::to_string(landmark) + ".bin"; }

}  // namespace

void ViewOptions::Check() const {
  CheckOption(size >= 8 && size <= 1024, "ViewOptions", "size", "must be 8..1024 px", size);
  CheckOption(max_sequence_gap >= 1 && max_sequence_gap <= kMaxFrames, "ViewOptions", "max_sequence_gap",
              "must be 1..1000000 frame", max_sequence_gap);
  CheckOption(threads >= 0 && threads <= kMaxThreads, "ViewOptions", "threads", "must be 0..1024", threads);
}

Box ViewBox(const Box& box, double view_w, double view_h, double panorama_width) {
  Box b{box.CenterX() - 0.5 * view_w, box.CenterY() - 0.5 * view_h, view_w, view_h};
  if (panorama_width > 0) b.x = WrapX(b.x, panorama_width);
  return b;
}

cv::Mat ExtractView(const cv::Mat& image, const Box& box, double view_w, double view_h, bool panorama,
                    const ViewOptions& options) {
  SLOWMARK_CHECK(image.type() == CV_8UC3 || image.type() == CV_8UC1) << "8-bit BGR or grey image";
  SLOWMARK_CHECK(view_w > 0 && view_h > 0) << "empty view box";
  const Box v = ViewBox(box, view_w, view_h, 0.0);
  const int x0 = int(std::floor(v.x)), y0 = int(std::floor(v.y));
  const int w = std::max(1, int(std::lround(v.w))), h = std::max(1, int(std::lround(v.h)));
  cv::Mat crop = CropWrapped(image, x0, y0, w, h, panorama);
  if (!options.colour && crop.channels() == 3) cv::cvtColor(crop, crop, cv::COLOR_BGR2GRAY);
  if (options.colour && crop.channels() == 1) cv::cvtColor(crop, crop, cv::COLOR_GRAY2BGR);
  cv::Mat view;
  const bool shrink = w > options.size || h > options.size;
  cv::resize(crop, view, cv::Size(options.size, options.size), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return view;
}

std::vector<std::vector<cv::Mat>> ViewStream::Sequences() const {
  std::vector<std::vector<cv::Mat>> out;
  for (size_t i = 0; i < views.size(); ++i) {
    if (i == 0 || sequences[i] != sequences[i - 1]) out.emplace_back();
    out.back().push_back(views[i]);
  }
  return out;
}

std::vector<ViewStream> ExtractViewStreams(const Recording& recording, const std::vector<DetectionRow>& detections,
                                           const std::vector<ViewBoxSize>& landmarks, const ViewOptions& options,
                                           const AnchorBoards* boards) {
  options.Check();
  const bool panorama = recording.info.camera.type == CameraModelType::kPanorama;
  std::map<long, size_t> index_of;
  for (size_t i = 0; i < recording.frames.size(); ++i) index_of[recording.frames[i].frame] = i;
  std::map<int, const ViewBoxSize*> size_of;
  for (const ViewBoxSize& l : landmarks) size_of[l.landmark] = &l;
  std::map<size_t, std::vector<const DetectionRow*>> by_frame;
  for (const DetectionRow& d : detections) {
    const auto it = index_of.find(d.frame);
    if (it == index_of.end())
      throw Error("views: detections name frame " + std::to_string(d.frame) + ", which the recording " +
                  recording.dir.string() + " does not have");
    if (!size_of.count(d.landmark))
      throw Error("views: detections name landmark " + std::to_string(d.landmark) + ", which has no view box");
    by_frame[it->second].push_back(&d);
  }
  // The views stay in memory until written (and once more as the serialized arrays).
  const double view_bytes = double(options.size) * options.size * (options.colour ? 3 : 1);
  CheckMemory(2.0 * view_bytes * double(detections.size()),
              "views: " + std::to_string(detections.size()) + " views of " + std::to_string(options.size) + " px",
              "use fewer frames or detections, grey views (no --colour), or raise --max-memory");
  std::vector<size_t> frames;
  for (const auto& f : by_frame) frames.push_back(f.first);
  // Per frame, the views of its detections.
  std::vector<std::vector<cv::Mat>> per_frame(frames.size());
  ProgressOptions p = DefaultProgressOptions();
  Progress progress("extract views", long(frames.size()), p);
  ParallelFor(int(frames.size()), options.threads, [&](int k) {
    cv::Mat image = recording.LoadImage(frames[size_t(k)]);
    if (boards) boards->Hide(frames[size_t(k)], &image);
    for (const DetectionRow* d : by_frame[frames[size_t(k)]]) {
      const ViewBoxSize& m = *size_of.at(d->landmark);
      per_frame[size_t(k)].push_back(ExtractView(image, d->box, m.view_w, m.view_h, panorama, options));
    }
    progress.Advance();
  });
  progress.Finish();
  std::vector<ViewStream> streams;
  std::map<int, size_t> stream_of;
  std::map<int, long> last_index;
  for (const ViewBoxSize& m : landmarks) {
    stream_of[m.landmark] = streams.size();
    ViewStream s;
    s.landmark = m.landmark;
    s.name = m.name;
    s.view_w = m.view_w;
    s.view_h = m.view_h;
    s.size = options.size;
    s.channels = options.colour ? 3 : 1;
    streams.push_back(s);
  }
  const double pano_width = panorama ? recording.info.camera.width : 0.0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto& dets = by_frame[frames[k]];
    for (size_t j = 0; j < dets.size(); ++j) {
      ViewStream& s = streams[stream_of.at(dets[j]->landmark)];
      const long index = long(frames[k]);
      const auto last = last_index.find(s.landmark);
      const bool new_sequence = last == last_index.end() || index - last->second > options.max_sequence_gap;
      s.sequences.push_back(s.sequences.empty() ? 0 : s.sequences.back() + (new_sequence ? 1 : 0));
      last_index[s.landmark] = index;
      s.frames.push_back(dets[j]->frame);
      s.boxes.push_back(ViewBox(dets[j]->box, s.view_w, s.view_h, pano_width));
      s.scores.push_back(float(dets[j]->score));
      s.views.push_back(per_frame[k][j]);
    }
  }
  return streams;
}

std::vector<ViewStream> ExtractViewStreams(const Recording& recording, const std::vector<DetectionRow>& detections,
                                           const LandmarkDetector& detector, const ViewOptions& options,
                                           const AnchorBoards* boards) {
  std::vector<ViewBoxSize> sizes;
  for (const LandmarkModel& m : detector.models()) sizes.push_back({m.id, m.name, m.view_w, m.view_h});
  for (const DetectionRow& d : detections) detector.model(d.landmark);  // throws for a landmark the detector does not know
  return ExtractViewStreams(recording, detections, sizes, options, boards);
}

void WriteViewStreams(const std::filesystem::path& dir, const Recording& recording,
                      const std::vector<ViewStream>& streams, bool overwrite) {
  nlohmann::json landmarks = nlohmann::json::array();
  AtomicDirectory folder(dir, overwrite);
  int size = streams.empty() ? kViewSide : streams.front().size;
  int channels = streams.empty() ? 1 : streams.front().channels;
  for (const ViewStream& s : streams) {
    const size_t n = s.views.size();
    TypedArrayWriter arrays;
    std::vector<std::int64_t> frames(s.frames.begin(), s.frames.end()), sequences(s.sequences.begin(), s.sequences.end());
    std::vector<float> boxes;
    for (const Box& b : s.boxes) boxes.insert(boxes.end(), {float(b.x), float(b.y), float(b.w), float(b.h)});
    std::string pixels;
    pixels.reserve(n * size_t(s.size) * size_t(s.size) * size_t(s.channels));
    for (const cv::Mat& v : s.views) {
      SLOWMARK_CHECK(v.rows == s.size && v.cols == s.size && v.channels() == s.channels && v.depth() == CV_8U)
          << "view of the wrong shape";
      for (int r = 0; r < v.rows; ++r) pixels.append(v.ptr<char>(r), size_t(v.cols) * v.elemSize());
    }
    arrays.PutI64("frames", frames, {n});
    arrays.PutI64("sequences", sequences, {n});
    arrays.PutF32("boxes", boxes, {n, 4});
    arrays.PutF32("scores", s.scores, {n});
    arrays.PutU8("views", pixels, {n, std::uint64_t(s.size), std::uint64_t(s.size), std::uint64_t(s.channels)});
    const std::string bytes = arrays.Serialize();
    WriteFileAtomic(folder.path() / FileOf(s.landmark), bytes);
    landmarks.push_back({{"id", s.landmark},
                         {"name", s.name},
                         {"file", FileOf(s.landmark)},
                         {"view_box", {s.view_w, s.view_h}},
                         {"views", n},
                         {"sequences", s.sequences.empty() ? 0 : s.sequences.back() + 1}});
    landmarks.back().update(FileEntry(bytes));
  }
  nlohmann::json j = {{"format", kFormat},          {"format_version", kViewsFormatVersion},
                      {"recording", recording.dir.string()}, {"size", size},
                      {"channels", channels},       {"landmarks", landmarks}};
  WriteSealedManifest(folder, "views.json", j);
  folder.Commit();
}

namespace {
nlohmann::json ReadManifest(const std::filesystem::path& dir) {
  const std::string file = (dir / "views.json").string();
  const nlohmann::json j = ReadModelManifest(
      dir, {"views.json", kFormat, kViewsFormatVersion, "a view stream folder",
            "views from another slowmark version: run slowmark landmarks views again"});
  if (!j.contains("landmarks") || !j["landmarks"].is_array()) throw Error(file + ": field 'landmarks': missing array");
  return j;
}
}  // namespace

std::vector<int> ViewStreamLandmarks(const std::filesystem::path& dir) {
  std::vector<int> ids;
  const nlohmann::json manifest = ReadManifest(dir);
  for (const auto& l : manifest["landmarks"])
    ids.push_back(int(JsonInt(l, "id", 0, 1000000, (dir / "views.json").string(), 0, "landmarks[].id")));
  return ids;
}

ViewStream ReadViewStream(const std::filesystem::path& dir, int landmark) {
  const nlohmann::json j = ReadManifest(dir);
  const std::string manifest = (dir / "views.json").string();
  const nlohmann::json* entry = nullptr;
  ViewStream s;
  std::string name;
  try {  // value() and get() throw nlohmann::json::exception on a wrong type
    for (const auto& l : j["landmarks"])
      if (l.is_object() && l.value("id", -1) == landmark) entry = &l;
    if (!entry) throw Error(manifest + ": no view stream for landmark " + std::to_string(landmark));
    s.landmark = landmark;
    s.name = entry->value("name", "");
    const auto view_box = entry->at("view_box").get<std::vector<double>>();
    if (view_box.size() != 2) throw Error(manifest + ": field 'view_box': must be [w, h]");
    s.view_w = view_box[0];
    s.view_h = view_box[1];
    s.size = int(JsonInt(j, "size", 8, 1024, manifest));
    s.channels = int(JsonInt(j, "channels", 1, 3, manifest));
    name = entry->value("file", FileOf(landmark));
  } catch (const nlohmann::json::exception& e) {
    throw Error(manifest + ": landmark " + std::to_string(landmark) + ": " + e.what());
  }
  if (s.size < 8 || s.size > 1024 || (s.channels != 1 && s.channels != 3))
    throw Error(manifest + ": field 'size' / 'channels': size must be 8..1024 and channels 1 or 3");
  const std::string file = (dir / name).string();
  const std::string bytes = ReadListedFile(dir, name, *entry, manifest);  // a file of the folder itself
  const auto arrays = ParseTypedArrays(bytes, file);
  const long n = long(RequireArray(arrays, "frames", "i64", {-1}, file).shape[0]);
  const auto frames = RequireArray(arrays, "frames", "i64", {n}, file).I64();
  const auto sequences = RequireArray(arrays, "sequences", "i64", {n}, file).I64();
  const auto boxes = RequireArray(arrays, "boxes", "f32", {n, 4}, file).F32();
  s.scores = RequireArray(arrays, "scores", "f32", {n}, file).F32();
  const TypedArray& views = RequireArray(arrays, "views", "u8", {n, s.size, s.size, s.channels}, file);
  const size_t view_bytes = size_t(s.size) * size_t(s.size) * size_t(s.channels);
  for (long i = 0; i < n; ++i) {
    if (i > 0 && (frames[size_t(i)] <= frames[size_t(i - 1)] || sequences[size_t(i)] < sequences[size_t(i - 1)]))
      throw Error(file + ": view " + std::to_string(i) + ": frames must increase and sequences must not decrease");
    s.frames.push_back(long(frames[size_t(i)]));
    s.sequences.push_back(int(sequences[size_t(i)]));
    s.boxes.push_back({boxes[size_t(4 * i)], boxes[size_t(4 * i + 1)], boxes[size_t(4 * i + 2)], boxes[size_t(4 * i + 3)]});
    cv::Mat v(s.size, s.size, s.channels == 3 ? CV_8UC3 : CV_8UC1);
    std::copy(views.bytes.begin() + long(size_t(i) * view_bytes), views.bytes.begin() + long(size_t(i + 1) * view_bytes),
              v.ptr<char>(0));
    s.views.push_back(v);
  }
  return s;
}

}  // namespace slowmark
