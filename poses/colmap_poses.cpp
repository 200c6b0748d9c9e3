#include "poses/colmap_poses.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/recording.h"
#include "poses/colmap_mapping.h"
#include "poses/colmap_model.h"
#include "poses/colmap_runner.h"
#include "poses/colmap_projection.h"
#include "poses/ground_plane.h"
#include "poses/odometry_alignment.h"
#include "poses/similarity.h"
#include "poses/tum.h"

namespace slowmark {

namespace fs = std::filesystem;

std::string ToString(PoseAlignment alignment) {
  switch (alignment) {
    case PoseAlignment::kAuto: return "auto";
    case PoseAlignment::kOdometry: return "odometry";
    case PoseAlignment::kTruth: return "truth";
    case PoseAlignment::kTags: return "tags";
    case PoseAlignment::kNone: return "none";
  }
  return "?";
}

PoseAlignment PoseAlignmentFromString(const std::string& name) {
  for (PoseAlignment a : {PoseAlignment::kAuto, PoseAlignment::kOdometry, PoseAlignment::kTruth,
                          PoseAlignment::kTags, PoseAlignment::kNone})
    if (ToString(a) == name) return a;
  throw UsageError("--align must be auto, odometry, truth, tags or none, not '" + name + "'");
}

void ColmapPosesOptions::Check() const {
  input.Check();
  odometry.Check();
  if (align == PoseAlignment::kTags) tags.Check();
  if (colmap.empty()) throw UsageError("--colmap must name the COLMAP executable");
  if (overlap < 1) throw UsageError("--overlap must be >= 1 frame");
  if (init != "auto" && init != "default" && init != "forward")
    throw UsageError("--init must be auto, default or forward");
  if (!(align_threshold > 0)) throw UsageError("--align-threshold must be > 0 m");
  if (num_threads == 0 || num_threads < -1) throw UsageError("--threads must be >= 1 or -1");
  if (!vocab_tree.empty() && !fs::is_regular_file(vocab_tree))
    throw UsageError("--vocab-tree " + vocab_tree.string() + ": no such file");
  if (!model.empty() && !fs::is_directory(model))
    throw UsageError("--model " + model.string() + ": no such folder");
}

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- stage 3: one robot pose per frame in the model's frame ---------------------------------

struct FrameInModel {
  bool registered = false;
  int views = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();            // model units
  Eigen::Matrix3d world_from_robot = Eigen::Matrix3d::Identity();
  std::vector<std::pair<int, Eigen::Matrix3d>> world_from_camera;  // per registered view
  double reprojection_error = std::nan("");                   // px, mean over views
  double view_spread = 0;                                      // model units
};

// Which prepared image a model image is: by name (ours, or the recording's file name).
std::map<std::string, const ColmapInputImage*> NameIndex(const ColmapInput& input,
                                                         const Recording& rec) {
  std::map<std::string, const ColmapInputImage*> index;
  for (const ColmapInputImage& image : input.images) {
    index[image.name] = &image;
    if (!input.cut) index[rec.ImagePath(image.frame_index).filename().string()] = &image;
  }
  return index;
}

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

std::vector<FrameInModel> CombineViews(const ColmapModel& model, const ColmapInput& input,
                                       const Recording& rec, std::vector<std::string>* warnings) {
  const auto index = NameIndex(input, rec);
  std::vector<FrameInModel> frames(rec.frames.size());
  std::vector<Eigen::Matrix3d> rotation_sum(rec.frames.size(), Eigen::Matrix3d::Zero());
  std::vector<std::vector<Eigen::Vector3d>> centres(rec.frames.size());
  std::vector<std::vector<double>> errors(rec.frames.size());
  size_t unknown = 0;
  for (const auto& [id, image] : model.images) {
    const auto it = index.find(fs::path(image.name).filename().string());
    if (it == index.end()) { ++unknown; continue; }
    const ColmapInputImage& in = *it->second;
    const Eigen::Matrix3d world_from_camera = image.WorldFromCameraRotation();
    rotation_sum[in.frame_index] += world_from_camera * in.robot_from_camera.transpose();
    centres[in.frame_index].push_back(image.CenterInWorld());
    frames[in.frame_index].world_from_camera.push_back({in.view, world_from_camera});
    const double e = MeanReprojectionError(model, id);
    if (std::isfinite(e)) errors[in.frame_index].push_back(e);
  }
  if (unknown)
    warnings->push_back(std::to_string(unknown) +
                        " images of the COLMAP model match no frame of the recording by name");
  for (size_t i = 0; i < frames.size(); ++i) {
    FrameInModel& f = frames[i];
    f.views = int(centres[i].size());
    if (f.views == 0) continue;
    f.registered = true;
    f.world_from_robot = ProjectToRotation(rotation_sum[i]);
    for (const auto& c : centres[i]) f.centre += c / f.views;
    for (const auto& c : centres[i]) f.view_spread = std::max(f.view_spread, (c - f.centre).norm());
    double sum = 0;
    for (double e : errors[i]) sum += e;
    if (!errors[i].empty()) f.reprojection_error = sum / errors[i].size();
  }
  return frames;
}

// ---- stages 4 and 5: level, then align in the plane -----------------------------------------

struct Aligned {
  GroundPlane plane;
  Similarity2 planar;                   // level frame (model units) -> world (m)
  double z_offset = 0;                  // m, camera height correction of the 3D poses
  std::vector<std::optional<Pose2>> robot_in_world;
  std::vector<double> residual;         // m, NaN when not registered or no target
  std::vector<bool> inlier;
};

std::optional<Pose2> Target(const FrameRecord& frame, PoseAlignment align) {
  return align == PoseAlignment::kOdometry ? frame.odom : frame.truth;
}

Similarity2 FitPlanar(const std::vector<FrameInModel>& frames, const Recording& rec,
                      const GroundPlane& plane, const ColmapPosesOptions& options,
                      PoseAlignment align, std::vector<bool>* inlier) {
  std::vector<size_t> used;
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].registered && Target(rec.frames[i], align)) used.push_back(i);
  if (used.size() < 3)
    throw Error("only " + std::to_string(used.size()) + " registered frames have " +
                ToString(align) + " poses to align to; at least 3 are needed");
  Eigen::Matrix2Xd src(2, used.size()), dst(2, used.size());
  for (size_t k = 0; k < used.size(); ++k) {
    src.col(k) = (plane.level_from_model * frames[used[k]].centre).head<2>();
    const Pose2 t = *Target(rec.frames[used[k]], align);
    dst.col(k) = Eigen::Vector2d(t.x, t.y);
  }
  inlier->assign(frames.size(), false);
  if (align == PoseAlignment::kOdometry) {
    std::vector<Eigen::Vector2d> level_xy;
    std::vector<double> level_yaw;
    std::vector<Pose2> odometry;
    for (size_t k = 0; k < used.size(); ++k) {
      level_xy.push_back(src.col(k));
      level_yaw.push_back(LevelYaw(plane, frames[used[k]].world_from_robot));
      odometry.push_back(*Target(rec.frames[used[k]], align));
    }
    const Similarity2 t = AlignToOdometry(level_xy, level_yaw, odometry, options.odometry);
    const std::vector<double> residuals = AlignmentResiduals(t, src, dst);
    for (size_t k = 0; k < used.size(); ++k)
      (*inlier)[used[k]] = residuals[k] <= options.align_threshold;
    return t;
  }
  RansacSimilarityOptions ransac;
  ransac.inlier_threshold = options.align_threshold;
  ransac.random_seed = options.random_seed;
  const RansacSimilarityResult<2> r = RansacSimilarity(src, dst, ransac);
  for (size_t k = 0; k < used.size(); ++k) (*inlier)[used[k]] = r.inliers[k];
  return r.transform;
}

// The lowest-id tag's frame: origin below its centre, x along its outward normal, metric.
Similarity2 TagFrame(const std::vector<FrameInModel>& frames, const Recording& rec,
                     const GroundPlane& plane, const ColmapPosesOptions& options,
                     ColmapPosesReport* report) {
  std::vector<ModelCamera> cameras;
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].registered)
      cameras.push_back({i, frames[i].centre, frames[i].world_from_robot * rec.info.robot_from_camera});
  const TagScaleResult tags = MeasureTagScale(rec, cameras, options.tags);
  report->tags = tags.tags;
  report->tag_side_spread = tags.side_spread;
  if (tags.side_spread > 0.05)
    report->warnings.push_back("the triangulated tags' sides differ by " +
                               std::to_string(int(std::lround(100 * tags.side_spread))) +
                               " %: are all boards of --tag-size?");
  const TriangulatedTag& first = tags.tags.front();
  const Eigen::Vector3d centre = plane.level_from_model * first.centre;
  const Eigen::Vector3d normal = plane.level_from_model * first.normal;
  if (std::hypot(normal.x(), normal.y()) < 0.3)
    report->warnings.push_back("tag " + std::to_string(first.id) +
                               " lies nearly flat: its normal gives a poor heading");
  Similarity2 t;
  t.scale = tags.metres_per_unit;
  t.rotation = Eigen::Rotation2Dd(-std::atan2(normal.y(), normal.x())).toRotationMatrix();
  t.translation = -t.scale * (t.rotation * centre.head<2>());
  return t;
}

Aligned AlignFrames(const std::vector<FrameInModel>& frames, const Recording& rec,
                    const ColmapPosesOptions& options, PoseAlignment align,
                    ColmapPosesReport* report) {
  Aligned a;
  std::vector<Eigen::Matrix3d> rotations;
  for (const FrameInModel& f : frames)
    if (f.registered) rotations.push_back(f.world_from_robot);
  a.plane = FitGroundPlane(rotations);
  a.inlier.assign(frames.size(), false);
  if (align == PoseAlignment::kTags)
    a.planar = TagFrame(frames, rec, a.plane, options, report);
  else if (align != PoseAlignment::kNone)
    a.planar = FitPlanar(frames, rec, a.plane, options, align, &a.inlier);
  const double heading = std::atan2(a.planar.rotation(1, 0), a.planar.rotation(0, 0));
  a.robot_in_world.resize(frames.size());
  a.residual.assign(frames.size(), std::nan(""));
  std::vector<double> heights;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].registered) continue;
    const Eigen::Vector3d level = a.plane.level_from_model * frames[i].centre;
    const Eigen::Vector2d xy = a.planar(level.head<2>());
    a.robot_in_world[i] =
        Pose2{xy.x(), xy.y(), WrapAngle(LevelYaw(a.plane, frames[i].world_from_robot) + heading)};
    heights.push_back(a.planar.scale * level.z());
    if (align == PoseAlignment::kNone || align == PoseAlignment::kTags) continue;
    if (const auto t = Target(rec.frames[i], align))
      a.residual[i] = std::hypot(xy.x() - t->x, xy.y() - t->y);
  }
  a.z_offset = rec.info.camera_height - Median(heights);
  return a;
}

// ---- stage 6: write -------------------------------------------------------------------------

std::string Number(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string QualityCsv(const std::vector<FrameInModel>& frames, const Aligned& a,
                       const Recording& rec) {
  std::ostringstream s;
  s << "frame,registered,views_registered,reprojection_error_px,alignment_residual_m,inlier,"
       "view_spread_m\n";
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameInModel& f = frames[i];
    s << rec.frames[i].frame << "," << (f.registered ? 1 : 0) << "," << f.views << ","
      << Number(f.reprojection_error) << "," << Number(a.residual[i]) << ","
      << (a.inlier[i] ? 1 : 0) << ","
      << (f.registered ? Number(f.view_spread * a.planar.scale) : "") << "\n";
  }
  return s.str();
}

// Aligned 3D camera poses (world_from_camera), one TUM file per view.
std::map<int, std::vector<TumPose>> CameraPoses(const std::vector<FrameInModel>& frames,
                                                const Aligned& a, const Recording& rec) {
  Eigen::Matrix3d planar3 = Eigen::Matrix3d::Identity();
  planar3.topLeftCorner<2, 2>() = a.planar.rotation;
  const Eigen::Matrix3d world_from_model = planar3 * a.plane.level_from_model;
  std::map<int, std::vector<TumPose>> views;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].registered) continue;
    const Eigen::Vector3d level = a.plane.level_from_model * frames[i].centre;
    const Eigen::Vector2d xy = a.planar(level.head<2>());
    for (const auto& [view, world_from_camera] : frames[i].world_from_camera) {
      TumPose p;
      p.t = rec.frames[i].t;
      p.position = Eigen::Vector3d(xy.x(), xy.y(), a.planar.scale * level.z() + a.z_offset);
      p.orientation = Eigen::Quaterniond(world_from_model * world_from_camera).normalized();
      views[view].push_back(p);
    }
  }
  return views;
}

nlohmann::json ReportJson(const ColmapPosesReport& r, const Aligned& a) {
  nlohmann::json j;
  j["colmap_version"] = r.colmap_version;
  j["frames"] = r.frames;
  j["registered_frames"] = r.registered_frames;
  j["images"] = r.images;
  j["registered_images"] = r.registered_images;
  j["mapper_init"] = r.mapper_init;
  j["align"] = ToString(r.align);
  j["scale_m_per_unit"] = r.scale;
  j["heading_rad"] = std::atan2(a.planar.rotation(1, 0), a.planar.rotation(0, 0));
  j["translation_m"] = {a.planar.translation.x(), a.planar.translation.y()};
  const Eigen::Matrix3d& l = a.plane.level_from_model;
  j["level_from_model"] = {l(0, 0), l(0, 1), l(0, 2), l(1, 0), l(1, 1), l(1, 2), l(2, 0), l(2, 1), l(2, 2)};
  j["z_offset_m"] = a.z_offset;
  j["inliers"] = r.inliers;
  j["median_residual_m"] = r.median_residual;
  j["max_residual_m"] = r.max_residual;
  j["median_reprojection_error_px"] = r.median_reprojection_error;
  j["median_tilt_deg"] = r.median_tilt_deg;
  j["colmap_seconds"] = r.colmap_seconds;
  j["own_seconds"] = r.own_seconds;
  if (!r.tags.empty()) {
    nlohmann::json tags = nlohmann::json::array();
    for (const TriangulatedTag& t : r.tags)
      tags.push_back({{"id", t.id}, {"views", t.views}, {"side_m", t.side * r.scale},
                      {"rms_ray_distance_m", t.rms_ray_distance * r.scale}});
    j["tags"] = tags;
    j["tag_side_spread"] = r.tag_side_spread;
  }
  j["warnings"] = r.warnings;
  return j;
}

void WriteOutput(const Recording& rec, const std::vector<FrameInModel>& frames,
                 const Aligned& a, const ColmapWork& work, const fs::path& model_dir,
                 const ColmapPosesOptions& options, RecordingWriter* writer,
                 ColmapPosesReport* report) {
  std::vector<FrameRecord> out = rec.frames;
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].truth = a.robot_in_world[i];
    try {
      out[i].image = writer->AddImageFile(out[i].frame, rec.ImagePath(i), /*link=*/true);
    } catch (const Error&) {
      out[i].image = writer->AddImageFile(out[i].frame, rec.ImagePath(i), /*link=*/false);
    }
  }
  for (const char* extra : {"scene.json", "map.png", "truth.csv"})
    if (fs::is_regular_file(rec.dir / extra)) writer->WriteFile(extra, ReadFile(rec.dir / extra));
  writer->WriteFile("colmap/quality.csv", QualityCsv(frames, a, rec));
  for (const auto& [view, poses] : CameraPoses(frames, a, rec)) {
    const std::string name = view == 0 ? "colmap/camera_poses.tum"
                                       : "colmap/camera_poses_view" + std::to_string(view) + ".tum";
    writer->WriteFile(name, TumText(poses, "world_from_camera after the alignment; view " +
                                               std::to_string(view)));
  }
  WriteColmapModelText(ReadColmapModel(model_dir), work.dir / "sparse_text");
  if (!options.keep_work) {
    fs::remove_all(work.images);
    fs::remove(work.database);
    fs::remove(work.database.string() + "-shm");
    fs::remove(work.database.string() + "-wal");
    fs::remove_all(work.sparse);
  }
  writer->WriteFile("colmap/poses.json", ReportJson(*report, a).dump(2) + "\n");
  writer->Commit(out, rec.has_odometry, rec.has_zones);
}

PoseAlignment ResolveAlignment(PoseAlignment align, const Recording& rec) {
  if (align == PoseAlignment::kAuto) {
    if (rec.has_odometry) return PoseAlignment::kOdometry;
    throw UsageError(rec.dir.string() +
                     " has no odometry to align to: choose --align truth (the recording's own "
                     "truth columns) or --align none (COLMAP's scale)");
  }
  if (align == PoseAlignment::kOdometry && !rec.has_odometry)
    throw UsageError(rec.dir.string() + " has no odometry (frames.csv has no odom_* columns)");
  return align;
}

void Summarise(const std::vector<FrameInModel>& frames, const Aligned& a,
               ColmapPosesReport* report) {
  std::vector<double> residuals, errors;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].registered) continue;
    ++report->registered_frames;
    report->registered_images += frames[i].views;
    report->inliers += a.inlier[i];
    if (std::isfinite(a.residual[i])) residuals.push_back(a.residual[i]);
    if (std::isfinite(frames[i].reprojection_error)) errors.push_back(frames[i].reprojection_error);
  }
  report->scale = a.planar.scale;
  report->median_residual = Median(residuals);
  report->max_residual =
      residuals.empty() ? std::nan("") : *std::max_element(residuals.begin(), residuals.end());
  report->median_reprojection_error = Median(errors);
  report->median_tilt_deg = a.plane.median_tilt * 180 / kPi;
  if (report->registered_frames * 10 < report->frames * 9)
    report->warnings.push_back(std::to_string(report->frames - report->registered_frames) +
                               " frames were not registered: their truth is empty");
  if (report->align == PoseAlignment::kNone)
    report->warnings.push_back("--align none: positions are in COLMAP's arbitrary scale, not m");
}

}  // namespace

ColmapPosesReport ComputeColmapPoses(const fs::path& recording, const fs::path& out,
                                     const ColmapPosesOptions& options,
                                     const ProgressOptions& progress) {
  options.Check();
  const auto start = Clock::now();
  if (fs::exists(out) && fs::equivalent(out, recording))
    throw UsageError("--out must not be the input recording " + recording.string());
  const Recording rec = ReadRecording(recording);
  ColmapPosesReport report;
  report.frames = rec.frames.size();
  report.align = ResolveAlignment(options.align, rec);
  if (options.model.empty()) {
    RequireColmap(options.colmap);
    report.colmap_version = ColmapVersion(options.colmap).value_or("");
  }
  RecordingInfo info = rec.info;
  info.source = {{"tool", "slowmark poses colmap"},
                 {"input", fs::absolute(recording).string()},
                 {"input_source", rec.info.source},
                 {"align", ToString(report.align)}};
  RecordingWriterOptions writer_options;
  writer_options.overwrite = options.overwrite;
  RecordingWriter writer(out, info, writer_options);
  ColmapWork work;
  work.dir = writer.temp_dir() / "colmap";
  work.images = work.dir / "images";
  work.database = work.dir / "database.db";
  work.sparse = work.dir / "sparse";
  work.log = work.dir / "colmap.log";
  const ColmapInput input = PrepareColmapInput(rec, work.images, options.input, progress);
  report.images = input.images.size();
  double colmap_seconds = 0;
  fs::path model_dir = options.model;
  if (model_dir.empty()) {
    const auto colmap_start = Clock::now();
    ExtractAndMatch(input, options, work, progress);
    const MappedModel mapped = MapWithRetry(input, options, work, progress);
    model_dir = mapped.folder;
    report.mapper_init = mapped.init;
    colmap_seconds = Seconds(colmap_start);
  } else {
    report.mapper_init = "imported";
  }
  const ColmapModel model = ReadColmapModel(model_dir);
  const std::vector<FrameInModel> frames = CombineViews(model, input, rec, &report.warnings);
  const Aligned aligned = AlignFrames(frames, rec, options, report.align, &report);
  Summarise(frames, aligned, &report);
  report.colmap_seconds = colmap_seconds;
  report.own_seconds = Seconds(start) - colmap_seconds;
  WriteOutput(rec, frames, aligned, work, model_dir, options, &writer, &report);
  return report;
}

void ColmapPosesReport::Print(std::ostream& out) const {
  out << "registered " << registered_frames << " of " << frames << " frames (" << registered_images
      << " of " << images << " images; mapper init " << mapper_init << ")\n";
  out << "aligned to " << ToString(align);
  if (align == PoseAlignment::kTags) {
    out << ": scale " << scale << " m per unit from " << tags.size() << " tags (sides differ by "
        << 100 * tag_side_spread << " %); world frame of tag " << tags.front().id;
  } else if (align != PoseAlignment::kNone)
    out << ": scale " << scale << " m per unit, " << inliers << " inliers, residual median "
        << median_residual << " m, max " << max_residual << " m";
  out << "\nreprojection error median " << median_reprojection_error << " px; cameras' tilt "
      << "against the ground normal median " << median_tilt_deg << " deg\n";
  out << "time: COLMAP " << colmap_seconds << " s, slowmark " << own_seconds << " s\n";
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
}

}  // namespace slowmark
