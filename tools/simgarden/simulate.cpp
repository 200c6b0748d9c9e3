#include "tools/simgarden/simulate.h"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <random>

#include "core/limits.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/recording.h"
#include "tools/simgarden/renderer.h"
#include "tools/simgarden/trajectory.h"

namespace slowmark::sim {
namespace {

struct FramePlan {
  Pose2 pose;
  CameraPose camera;
  float exposure_gain = 1;
  double time = 0;
};

// Camera poses with pitch/roll vibration and height bumps; exposure gain as a random walk.
std::vector<FramePlan> PlanFrames(const std::vector<Pose2>& poses, const SimulateOptions& o,
                                  const RecordingInfo& info) {
  std::mt19937_64 rng(o.random_seed * 0x94D049BB133111EBull + 7);
  std::normal_distribution<double> gauss(0, 1);
  const double sigma = o.vibration_deg * kPi / 180;
  const double keep = 0.7, drive = sigma * std::sqrt(1 - keep * keep);
  double pitch = 0, roll = 0, log_gain = 0;
  std::vector<FramePlan> plan(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    pitch = keep * pitch + drive * gauss(rng);
    roll = keep * roll + drive * gauss(rng);
    log_gain = 0.95 * log_gain + 0.03 * gauss(rng);
    FramePlan& f = plan[k];
    f.pose = poses[k];
    f.time = k / o.frame_rate;
    f.exposure_gain = float(std::exp(log_gain));
    const Mat3 world_from_robot = (Eigen::AngleAxisd(poses[k].yaw, Vec3::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                                   Eigen::AngleAxisd(roll, Vec3::UnitX())).toRotationMatrix();
    f.camera.world_from_camera = world_from_robot * info.robot_from_camera;
    f.camera.position = Vec3(poses[k].x, poses[k].y, o.camera_height + 0.004 * gauss(rng));
  }
  return plan;
}

std::vector<TruthRow> TruthFor(const Renderer& renderer, const CameraModel& camera,
                               const FramePlan& f, long frame) {
  std::vector<TruthRow> rows;
  const Scene& scene = renderer.scene();
  for (const TagBoard& tag : scene.tags) {
    TruthRow r{frame, "tag", tag.id, {}, false};
    const std::vector<Vec3> corners = tag.BorderCorners();
    if (!ProjectBox(camera, f.camera, corners, 1, &r.box)) continue;
    r.visible = RegionVisible(renderer, camera, f.camera, corners, tag.normal, f.time);
    rows.push_back(r);
  }
  for (const LandmarkRegion& lm : scene.landmarks) {
    TruthRow r{frame, "landmark", lm.id, {}, false};
    const std::vector<Vec3> corners = lm.Corners();
    if (!ProjectBox(camera, f.camera, corners, 8, &r.box)) continue;
    r.visible = RegionVisible(renderer, camera, f.camera, corners, lm.normal, f.time);
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json Vec3Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json SceneJson(const Scene& scene, const MapGeometry& map) {
  nlohmann::json j;
  j["name"] = scene.name;
  j["lawn_area_m2"] = scene.LawnArea();
  for (const Vec2& p : scene.lawn) j["lawn"].push_back({p.x(), p.y()});
  // What the mower cannot drive over (core/lawn.h reads it for the coverage of a map).
  j["obstacles"] = nlohmann::json::array();
  for (const Footprint& f : scene.obstacles) {
    nlohmann::json o = {{"center", {f.center.x(), f.center.y()}}, {"low", f.low}};
    if (f.radius > 0) {
      o["radius"] = f.radius;
    } else {
      o["half"] = {f.half.x(), f.half.y()};
      o["yaw"] = f.yaw;
    }
    j["obstacles"].push_back(o);
  }
  for (const TagBoard& t : scene.tags) {
    nlohmann::json c;
    for (const Vec3& p : t.BorderCorners()) c.push_back(Vec3Json(p));
    j["tags"].push_back({{"id", t.id}, {"family", "tag36h11"}, {"tag_size_m", t.tag_size},
                         {"paper_m", {t.paper_width, t.paper_height}}, {"surface", t.surface_name},
                         {"corners", c}, {"normal", Vec3Json(t.normal)}});
  }
  for (const LandmarkRegion& l : scene.landmarks) {
    nlohmann::json c;
    for (const Vec3& p : l.Corners()) c.push_back(Vec3Json(p));
    j["landmarks"].push_back({{"id", l.id}, {"tag_id", l.tag_id}, {"name", l.name}, {"corners", c},
                              {"normal", Vec3Json(l.normal)}});
  }
  for (const Zone& z : scene.zones) {
    nlohmann::json poly;
    for (const Vec2& p : z.polygon) poly.push_back({p.x(), p.y()});
    j["zones"].push_back({{"name", z.name}, {"polygon", poly}});
  }
  j["map"] = {{"file", "map.png"}, {"min_x", map.min_x}, {"max_y", map.max_y},
              {"metres_per_pixel", map.metres_per_pixel}};
  return j;
}

std::string ImageName(long frame, const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "images/%06ld%s", frame, ext.c_str());
  return buf;
}
}  // namespace

void SimulateOptions::Check() const {
  // Own counts and rates first, so that the message names the option the user set.
  CheckOption(frames >= 0 && frames <= kMaxFrames, "SimulateOptions", "frames", "must be 0..1000000 (0 = default)",
              frames);
  SceneOptions so;
  so.name = scene;
  so.Check();
  TrajectoryOptions to;
  to.kind = trajectory;
  to.frames = frames;
  to.Check();
  MakeLighting(condition);  // throws on an unknown condition
  CheckOption(width >= 16 && width <= 16384, "SimulateOptions", "width", "must be in 16..16384 px", width);
  CheckOption(height >= 4 && height * 2 <= width, "SimulateOptions", "height",
              "must be >= 4 px and at most half the width (vertical field of view <= 180 deg)", height);
  CheckOption(std::abs(center_elevation_deg) + 180.0 * height / width <= 90.0, "SimulateOptions",
              "center_elevation_deg", "must keep the view within +-90 deg", center_elevation_deg);
  CheckOption(samples >= 1 && samples <= 4, "SimulateOptions", "samples", "must be 1..4", samples);
  CheckOption(frame_rate > 0 && frame_rate <= 1000, "SimulateOptions", "frame_rate", "must be finite, in (0, 1000] Hz",
              frame_rate);
  CheckOption(camera_height > 0.05 && camera_height <= 100, "SimulateOptions", "camera_height",
              "must be in (0.05, 100] m", camera_height);
  CheckOption(vibration_deg >= 0 && vibration_deg <= 45, "SimulateOptions", "vibration_deg", "must be 0..45 deg",
              vibration_deg);
  CheckOption(pinhole_width >= 16 && pinhole_width <= 16384, "SimulateOptions", "pinhole_width",
              "must be in 16..16384 px", pinhole_width);
  CheckOption(pinhole_height >= 16 && pinhole_height <= 16384, "SimulateOptions", "pinhole_height",
              "must be in 16..16384 px", pinhole_height);
  const bool no_grid = zone_grid_cols == 0 && zone_grid_rows == 0;
  CheckOption(no_grid || (zone_grid_cols >= 1 && zone_grid_cols <= 100), "SimulateOptions", "zone_grid_cols",
              "must be 0 (no grid) or 1..100, with zone_grid_rows likewise", zone_grid_cols);
  CheckOption(no_grid || (zone_grid_rows >= 1 && zone_grid_rows <= 100), "SimulateOptions", "zone_grid_rows",
              "must be 0 (no grid) or 1..100, with zone_grid_cols likewise", zone_grid_rows);
  CheckOption(image_extension == ".jpg" || image_extension == ".png", "SimulateOptions", "image_extension",
              "must be .jpg or .png", image_extension);
  CheckOption(pinhole_fov_deg > 10 && pinhole_fov_deg < 170, "SimulateOptions", "pinhole_fov_deg",
              "must be in (10, 170)", pinhole_fov_deg);
}

CameraModel SimulateOptions::Camera() const {
  return CameraModel::Panorama(width, height, 2 * kPi * height / width, center_elevation_deg * kPi / 180);
}

namespace {

RecordingInfo SimulatedInfo(const SimulateOptions& o) {
  RecordingInfo info;
  info.camera = o.Camera();
  info.camera_height = o.camera_height;
  info.frame_rate = o.frame_rate;
  info.source = {{"tool", "slowmark simulate"}, {"scene", o.scene}, {"trajectory", o.trajectory},
                 {"anchors", o.anchors}, {"condition", o.condition}, {"dynamic", o.dynamic},
                 {"seed", o.random_seed}, {"samples", o.samples}};
  return info;
}

// Each planned frame rendered and written (in parallel): its image name in `writer` and its
// truth boxes; with `pinhole_writer`, the same frame through `pinhole_camera` too.
struct RenderedFrames {
  std::vector<std::string> names;
  std::vector<std::vector<TruthRow>> truth;
};

RenderedFrames RenderFrames(const Renderer& renderer, const std::vector<FramePlan>& plan, const SimulateOptions& o,
                            const RecordingInfo& info, RecordingWriter* writer, RecordingWriter* pinhole_writer,
                            const CameraModel& pinhole_camera) {
  RenderedFrames out;
  out.names.resize(plan.size());
  out.truth.resize(plan.size());
  Progress progress("simulate " + o.scene, long(plan.size()), DefaultProgressOptions());
  cv::parallel_for_(cv::Range(0, int(plan.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const FramePlan& f = plan[k];
      SensorOptions sensor;
      sensor.exposure_gain = f.exposure_gain;
      sensor.noise_seed = o.random_seed * 1000003ull + uint64_t(k);
      const cv::Mat rad = renderer.RenderRadiance(info.camera, f.camera, f.time, o.samples, false);
      out.names[k] = writer->WriteImage(k, renderer.Develop(rad, sensor));
      out.truth[k] = TruthFor(renderer, info.camera, f, k);
      if (pinhole_writer) {
        const cv::Mat prad = renderer.RenderRadiance(pinhole_camera, f.camera, f.time, o.samples, false);
        pinhole_writer->WriteImage(k, renderer.Develop(prad, sensor));
      }
      progress.Advance();
    }
  });
  progress.Finish();
  return out;
}

// All truth rows in frame order, and in `report` the frames in which each tag and landmark is visible.
std::vector<TruthRow> CollectTruth(const std::vector<std::vector<TruthRow>>& truth, const Scene& scene,
                                   SimulateReport* report) {
  report->tag_visible_frames.assign(scene.tags.size(), 0);
  report->landmark_visible_frames.assign(scene.landmarks.size(), 0);
  std::vector<TruthRow> all;
  for (const auto& rows : truth)
    for (const TruthRow& r : rows) {
      all.push_back(r);
      if (!r.visible) continue;
      for (size_t i = 0; i < scene.tags.size(); ++i)
        if (r.kind == "tag" && scene.tags[i].id == r.id) ++report->tag_visible_frames[i];
      for (size_t i = 0; i < scene.landmarks.size(); ++i)
        if (r.kind == "landmark" && scene.landmarks[i].id == r.id) ++report->landmark_visible_frames[i];
    }
  return all;
}

// frames.csv's rows: time, image, truth pose, odometry and zone; the path length into `report`.
std::vector<FrameRecord> FrameRecords(const std::vector<FramePlan>& plan, const std::vector<std::string>& names,
                                      const std::vector<Pose2>& poses, const std::vector<Pose2>& odom,
                                      const Scene& scene, SimulateReport* report) {
  std::vector<FrameRecord> frames(plan.size());
  for (size_t k = 0; k < plan.size(); ++k) {
    frames[k].frame = long(k);
    frames[k].t = plan[k].time;
    frames[k].image = names[k];
    frames[k].truth = poses[k];
    frames[k].odom = odom[k];
    frames[k].zone = scene.ZoneAt({poses[k].x, poses[k].y});
    if (k > 0) report->path_length += std::hypot(poses[k].x - poses[k - 1].x, poses[k].y - poses[k - 1].y);
  }
  return frames;
}

}  // namespace

std::vector<Zone> ZoneGrid(const std::vector<Vec2>& lawn, int cols, int rows) {
  Vec2 lo = lawn.front(), hi = lawn.front();
  for (const Vec2& p : lawn) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 cell((hi.x() - lo.x()) / cols, (hi.y() - lo.y()) / rows);
  std::vector<Zone> zones;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Vec2 a(lo.x() + c * cell.x(), lo.y() + r * cell.y());
      zones.push_back({"c" + std::to_string(c + 1) + "r" + std::to_string(r + 1),
                       {a, a + Vec2(cell.x(), 0), a + cell, a + Vec2(0, cell.y())}});
    }
  return zones;
}

SimulateReport Simulate(const SimulateOptions& o, const std::filesystem::path& out) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  SceneOptions so;
  so.name = o.scene;
  so.anchors = o.anchors;
  so.dynamic = o.dynamic;
  so.random_seed = o.random_seed;
  Scene scene = BuildScene(so);
  if (o.zone_grid_cols > 0) scene.zones = ZoneGrid(scene.lawn, o.zone_grid_cols, o.zone_grid_rows);
  const Renderer renderer(scene, MakeLighting(o.condition));

  TrajectoryOptions to;
  to.kind = o.trajectory;
  to.frames = o.frames;
  to.frame_rate = o.frame_rate;
  to.random_seed = o.random_seed;
  const std::vector<Pose2> poses = MakeTrajectory(scene, to);
  OdometryOptions oo;
  oo.random_seed = o.random_seed;
  const std::vector<Pose2> odom = MakeOdometry(poses, oo);

  const RecordingInfo info = SimulatedInfo(o);
  RecordingWriterOptions wo;
  wo.overwrite = o.overwrite;
  wo.image_extension = o.image_extension;
  RecordingWriter writer(out, info, wo);
  std::unique_ptr<RecordingWriter> pinhole_writer;
  RecordingInfo pinhole_info = info;
  if (o.pinhole) {
    pinhole_info.camera = CameraModel::Pinhole(o.pinhole_width, o.pinhole_height, o.pinhole_fov_deg * kPi / 180);
    pinhole_writer = std::make_unique<RecordingWriter>(writer.temp_dir() / "pinhole", pinhole_info, wo);
  }

  const std::vector<FramePlan> plan = PlanFrames(poses, o, info);
  const RenderedFrames rendered = RenderFrames(renderer, plan, o, info, &writer, pinhole_writer.get(), pinhole_info.camera);
  SimulateReport report;
  report.frames = int(plan.size());
  const std::vector<TruthRow> all = CollectTruth(rendered.truth, scene, &report);
  const std::vector<FrameRecord> frames = FrameRecords(plan, rendered.names, poses, odom, scene, &report);
  const bool zones = !scene.zones.empty();
  MapGeometry map;
  map.min_x = scene.extent_min.x();
  map.max_y = scene.extent_max.y();
  map.metres_per_pixel = 0.05;
  writer.WriteFile("truth.csv", TruthCsv(all));
  writer.WriteFile("scene.json", SceneJson(scene, map).dump(2) + "\n");
  writer.WriteImageFile("map.png", renderer.TopDown(map.metres_per_pixel));
  if (pinhole_writer) {
    std::vector<FrameRecord> pframes = frames;
    for (size_t k = 0; k < pframes.size(); ++k) pframes[k].image = ImageName(long(k), o.image_extension);
    pinhole_writer->Commit(pframes, true, zones);
  }
  writer.Commit(frames, true, zones);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace slowmark::sim
