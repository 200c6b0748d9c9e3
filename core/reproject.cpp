#include "core/reproject.h"

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/options.h"
#include "core/recording.h"
#include "core/truth.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

constexpr int kWrapColumns = 2;  // enough for bilinear sampling across a panorama's seam
constexpr double kDeg = kPi / 180.0;

// u' = scale * u + offset along one image axis.
struct Axis {
  double scale = 1, offset = 0;
  double Map(double u) const { return scale * u + offset; }
};

// The exact per-axis affine map from `from` pixels to `to` pixels when one exists: same model
// (panorama or pinhole), same mounting, and the image domain maps onto the image domain.
std::optional<std::pair<Axis, Axis>> AffineBetween(const CameraModel& from,
                                                   const Eigen::Matrix3d& r_from,
                                                   const CameraModel& to,
                                                   const Eigen::Matrix3d& r_to) {
  if (from.type != to.type || from.type == CameraModelType::kFisheye) return std::nullopt;
  if ((r_from - r_to).norm() > 1e-9) return std::nullopt;
  if (from.distortion != to.distortion) return std::nullopt;  // undistortion is not affine
  Axis ax, ay;
  if (from.type == CameraModelType::kPanorama) {
    if (std::abs(from.vertical_fov - to.vertical_fov) > 1e-12 ||
        std::abs(from.center_elevation - to.center_elevation) > 1e-12)
      return std::nullopt;
    ax.scale = double(to.width) / from.width;
    ay.scale = double(to.height) / from.height;
    ax.offset = 0.5 * ax.scale - 0.5;
    ay.offset = 0.5 * ay.scale - 0.5;
  } else {
    ax.scale = to.fx / from.fx;
    ay.scale = to.fy / from.fy;
    ax.offset = to.cx - ax.scale * from.cx;
    ay.offset = to.cy - ay.scale * from.cy;
  }
  const auto same = [](double a, double b) { return std::abs(a - b) < 1e-6; };
  if (!same(ax.Map(-0.5), -0.5) || !same(ax.Map(from.width - 0.5), to.width - 0.5) ||
      !same(ay.Map(-0.5), -0.5) || !same(ay.Map(from.height - 0.5), to.height - 0.5))
    return std::nullopt;
  return std::make_pair(ax, ay);
}

std::string ImageName(const std::string& folder, long frame, const std::string& ext) {
  char name[64];
  std::snprintf(name, sizeof(name), "%06ld", frame);
  return folder + "/" + name + ext;
}

nlohmann::json RotationJson(const Eigen::Matrix3d& r) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < 9; ++i) j.push_back(r(i / 3, i % 3));
  return j;
}

nlohmann::json OptionsJson(const ReprojectOptions& o, const CameraModel& camera) {
  nlohmann::json yaws = nlohmann::json::array();
  for (double y : o.yaws) yaws.push_back(y / kDeg);
  return {{"to", ToString(o.to)},       {"width", camera.width},
          {"height", camera.height},    {"fov_deg", o.fov / kDeg},
          {"elevation_deg", o.elevation / kDeg}, {"yaws_deg", yaws}};
}

// Truth boxes through the exact affine map, or a note saying why they were dropped.
std::optional<std::string> MapTruth(const Recording& rec, const CameraModel& to,
                                    const Eigen::Matrix3d& r_to, std::string* note) {
  const auto affine = AffineBetween(rec.info.camera, rec.info.robot_from_camera, to, r_to);
  if (!affine) {
    *note = "truth.csv dropped: its boxes do not survive the change of camera model or "
            "orientation (" + ToString(rec.info.camera.type) + " -> " + ToString(to.type) + ")";
    return std::nullopt;
  }
  std::vector<TruthRow> rows = ReadTruth(rec.dir / "truth.csv");
  for (TruthRow& r : rows) {
    r.box.x = affine->first.Map(r.box.x);
    r.box.w *= affine->first.scale;
    r.box.y = affine->second.Map(r.box.y);
    r.box.h *= affine->second.scale;
  }
  return TruthCsv(rows);
}

struct View {
  double yaw = 0;
  Eigen::Matrix3d robot_from_camera;
  RemapTable table;
};

std::vector<View> BuildViews(const Recording& rec, const ReprojectOptions& o,
                             const CameraModel& to) {
  std::vector<View> views;
  for (double yaw : o.yaws) {
    View v;
    v.yaw = yaw;
    const double pitch = o.to == CameraModelType::kPinhole ? o.elevation : 0.0;
    v.robot_from_camera = ViewRotation(yaw, pitch);
    v.table = BuildRemapTable(rec.info.camera, rec.info.robot_from_camera, to, v.robot_from_camera);
    views.push_back(std::move(v));
  }
  return views;
}

nlohmann::json ViewsJson(const std::vector<View>& views, const CameraModel& to,
                         const std::string& ext) {
  nlohmann::json list = nlohmann::json::array();
  for (size_t k = 0; k < views.size(); ++k)
    list.push_back({{"index", k},
                    {"folder", k == 0 ? "images" : "views/" + std::to_string(k)},
                    {"extension", ext},
                    {"yaw_deg", views[k].yaw / kDeg},
                    {"robot_from_camera", RotationJson(views[k].robot_from_camera)}});
  return {{"camera", to.ToJson()}, {"views", list}};
}

// Reprojects every frame in parallel; returns the image names of view 0.
std::vector<std::string> WriteFrames(const Recording& rec, const std::vector<View>& views,
                                     const std::string& ext, const ProgressOptions& progress,
                                     RecordingWriter* writer) {
  std::vector<std::string> names(rec.frames.size());
  Progress bar("reproject", long(rec.frames.size()), progress);
  std::mutex error_mutex;
  std::string error;
  std::atomic<bool> failed{false};
  cv::parallel_for_(cv::Range(0, int(rec.frames.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end && !failed; ++i) {
      try {
        const cv::Mat image = rec.LoadImage(size_t(i));
        const long frame = rec.frames[size_t(i)].frame;
        names[size_t(i)] = writer->WriteImage(frame, ApplyRemapTable(image, views[0].table));
        for (size_t k = 1; k < views.size(); ++k)
          writer->WriteImageFile(ImageName("views/" + std::to_string(k), frame, ext),
                                 ApplyRemapTable(image, views[k].table));
        bar.Advance();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!failed) error = e.what();
        failed = true;
      }
    }
  });
  if (failed) throw Error(error);
  bar.Finish();
  return names;
}

}  // namespace

Eigen::Matrix3d ViewRotation(double yaw, double pitch) {
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d ry =
      Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return rz * ry * CameraFromRobotForward().transpose();
}

RemapTable BuildRemapTable(const CameraModel& from, const Eigen::Matrix3d& robot_from_from,
                           const CameraModel& to, const Eigen::Matrix3d& robot_from_to) {
  RemapTable table;
  table.wrap_columns = from.type == CameraModelType::kPanorama ? kWrapColumns : 0;
  table.map_x.create(to.height, to.width, CV_32FC1);
  table.map_y.create(to.height, to.width, CV_32FC1);
  const Eigen::Matrix3d from_from_to = robot_from_from.transpose() * robot_from_to;
  cv::parallel_for_(cv::Range(0, to.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      float* mx = table.map_x.ptr<float>(v);
      float* my = table.map_y.ptr<float>(v);
      for (int u = 0; u < to.width; ++u) {
        const Eigen::Vector3d ray = from_from_to * to.Unproject(Eigen::Vector2d(u, v));
        Eigen::Vector2d p;
        if (from.Project(ray, &p)) {
          mx[u] = float(p.x() + table.wrap_columns);
          my[u] = float(p.y());
        } else {
          mx[u] = my[u] = -1e4f;  // outside: black
        }
      }
    }
  });
  return table;
}

cv::Mat ApplyRemapTable(const cv::Mat& image, const RemapTable& table) {
  cv::Mat source = image;
  if (table.wrap_columns > 0)
    cv::copyMakeBorder(image, source, 0, 0, table.wrap_columns, table.wrap_columns,
                       cv::BORDER_WRAP);
  cv::Mat out;
  cv::remap(source, out, table.map_x, table.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  return out;
}

void ReprojectOptions::Check() const {
  CheckOption(to != CameraModelType::kFisheye, "ReprojectOptions", "to",
              "must be panorama or pinhole", ToString(to));
  CheckOption(width >= 0 && width <= 20000, "ReprojectOptions", "width",
              "must be in 0..20000 pixels (0 = default)", width);
  CheckOption(height >= 0 && height <= 20000, "ReprojectOptions", "height",
              "must be in 0..20000 pixels (0 = default)", height);
  const double max_fov = to == CameraModelType::kPinhole ? 179 * kDeg : kPi;
  CheckOption(fov == 0 || (fov > 0 && fov <= max_fov), "ReprojectOptions", "fov",
              to == CameraModelType::kPinhole ? "must be in (0, 179] deg"
                                              : "must be in (0, 180] deg",
              fov / kDeg);
  CheckOption(std::abs(elevation) < 0.5 * kPi, "ReprojectOptions", "elevation",
              "must be within +-90 deg", elevation / kDeg);
  CheckOption(!yaws.empty(), "ReprojectOptions", "yaws", "must hold at least one yaw",
              yaws.size());
  CheckOption(to == CameraModelType::kPinhole || yaws.size() == 1, "ReprojectOptions", "yaws",
              "must hold one yaw for a panorama", yaws.size());
  for (double y : yaws)
    CheckOption(std::isfinite(y), "ReprojectOptions", "yaws", "must be finite", y);
  CheckOption(image_extension == ".jpg" || image_extension == ".png", "ReprojectOptions",
              "image_extension", "must be .jpg or .png", image_extension);
  CheckOption(jpeg_quality >= 1 && jpeg_quality <= 100, "ReprojectOptions", "jpeg_quality",
              "must be in 1..100", jpeg_quality);
  OutputCamera().Check();
}

CameraModel ReprojectOptions::OutputCamera() const {
  CameraModel c;
  if (to == CameraModelType::kPinhole) {
    c.type = CameraModelType::kPinhole;
    c.width = width > 0 ? width : 640;
    c.height = height > 0 ? height : 480;
    const double hfov = fov > 0 ? fov : 90 * kDeg;
    c.fx = c.fy = 0.5 * c.width / std::tan(0.5 * hfov);
    c.cx = 0.5 * c.width - 0.5;
    c.cy = 0.5 * c.height - 0.5;
    return c;
  }
  c.type = CameraModelType::kPanorama;
  c.width = width > 0 ? width : 1440;
  c.height = height > 0 ? height : 240;
  c.vertical_fov = fov > 0 ? fov : 60 * kDeg;
  c.center_elevation = elevation;
  return c;
}

ReprojectReport ReprojectRecording(const fs::path& in, const fs::path& out,
                                   const ReprojectOptions& options,
                                   const ProgressOptions& progress) {
  options.Check();
  const Recording rec = ReadRecording(in);
  ReprojectReport report;
  report.camera = options.OutputCamera();
  const std::vector<View> views = BuildViews(rec, options, report.camera);
  report.views = views.size();

  RecordingInfo info = rec.info;
  info.camera = report.camera;
  info.robot_from_camera = views[0].robot_from_camera;
  info.source = {{"tool", "slowmark reproject"},
                 {"input", in.string()},
                 {"input_camera", rec.info.camera.ToJson()},
                 {"input_robot_from_camera", RotationJson(rec.info.robot_from_camera)},
                 {"input_source", rec.info.source},
                 {"options", OptionsJson(options, report.camera)}};
  RecordingWriterOptions writer_options;
  writer_options.overwrite = options.overwrite;
  writer_options.image_extension = options.image_extension;
  writer_options.jpeg_quality = options.jpeg_quality;
  RecordingWriter writer(out, info, writer_options);

  const std::vector<std::string> names =
      WriteFrames(rec, views, options.image_extension, progress, &writer);
  std::vector<FrameRecord> frames = rec.frames;
  for (size_t i = 0; i < frames.size(); ++i) frames[i].image = names[i];
  if (views.size() > 1)
    writer.WriteFile("views/views.json",
                     ViewsJson(views, report.camera, options.image_extension).dump(2) + "\n");
  if (rec.has_truth_file) {
    const auto truth = MapTruth(rec, report.camera, views[0].robot_from_camera, &report.truth_note);
    if (views.size() > 1 && truth)
      report.truth_note = "truth.csv describes images/ only (view 0), not views/";
    if (truth) writer.WriteFile("truth.csv", *truth);
    report.truth_copied = truth.has_value();
  }
  writer.Commit(frames, rec.has_odometry, rec.has_zones);
  report.frames = frames.size();
  return report;
}

}  // namespace slowmark
