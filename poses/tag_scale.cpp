#include "poses/tag_scale.h"

#include <Eigen/Dense>
#include <algorithm>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>

#include "core/error.h"

namespace slowmark {

void TagScaleOptions::Check() const {
  if (!(tag_size > 0))
    throw UsageError("--tag-size must be given (m, the side of a tag's black border) for "
                     "--align tags");
  if (min_views < 2) throw UsageError("--tag-min-views must be >= 2");
  detector.Check();
}

Eigen::Vector3d NearestPointToRays(const std::vector<Eigen::Vector3d>& centres,
                                   const std::vector<Eigen::Vector3d>& directions) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Vector3d d = directions[i].normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * centres[i];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  if (centres.size() < 2 || eig.eigenvalues()(0) < 1e-9 * std::max(1.0, eig.eigenvalues()(2)))
    throw Error("tag triangulation: the viewing rays are parallel (no baseline)");
  return a.ldlt().solve(b);
}

namespace {

struct Sighting {
  size_t camera = 0;
  std::array<Eigen::Vector2d, 4> corners;
};

std::map<int, std::vector<Sighting>> DetectTags(const Recording& rec,
                                                const std::vector<ModelCamera>& cameras,
                                                const AprilTagOptions& options) {
  std::map<int, std::vector<Sighting>> sightings;
  std::mutex mutex;
  const bool panorama = rec.info.camera.type == CameraModelType::kPanorama;
  cv::parallel_for_(cv::Range(0, int(cameras.size())), [&](const cv::Range& range) {
    AprilTagDetector detector(options);  // one per worker: libapriltag keeps state
    for (int i = range.start; i < range.end; ++i) {
      const auto detections = detector.Detect(rec.LoadImage(cameras[i].frame_index), panorama);
      std::lock_guard<std::mutex> lock(mutex);
      for (const AnchorDetection& d : detections) sightings[d.id].push_back({size_t(i), d.corners});
    }
  });
  return sightings;
}

TriangulatedTag Triangulate(int id, const std::vector<Sighting>& sightings, const Recording& rec,
                            const std::vector<ModelCamera>& cameras) {
  TriangulatedTag tag;
  tag.id = id;
  tag.views = int(sightings.size());
  double sum2 = 0;
  int rays = 0;
  for (int k = 0; k < 4; ++k) {
    std::vector<Eigen::Vector3d> centres, directions;
    for (const Sighting& s : sightings) {
      const ModelCamera& c = cameras[s.camera];
      centres.push_back(c.centre);
      directions.push_back(c.world_from_camera * rec.info.camera.Unproject(s.corners[k]));
    }
    tag.corners[k] = NearestPointToRays(centres, directions);
    for (size_t i = 0; i < centres.size(); ++i) {
      const Eigen::Vector3d d = directions[i].normalized();
      const Eigen::Vector3d v = tag.corners[k] - centres[i];
      sum2 += (v - v.dot(d) * d).squaredNorm();
      ++rays;
    }
  }
  tag.rms_ray_distance = std::sqrt(sum2 / rays);
  for (int k = 0; k < 4; ++k) {
    tag.centre += tag.corners[k] / 4;
    tag.side += (tag.corners[(k + 1) % 4] - tag.corners[k]).norm() / 4;
  }
  Eigen::Vector3d normal =
      (tag.corners[2] - tag.corners[0]).cross(tag.corners[3] - tag.corners[1]).normalized();
  Eigen::Vector3d towards = Eigen::Vector3d::Zero();
  for (const Sighting& s : sightings) towards += cameras[s.camera].centre - tag.centre;
  if (normal.dot(towards) < 0) normal = -normal;
  tag.normal = normal;
  return tag;
}

}  // namespace

TagScaleResult MeasureTagScale(const Recording& rec, const std::vector<ModelCamera>& cameras,
                               const TagScaleOptions& options) {
  options.Check();
  const auto sightings = DetectTags(rec, cameras, options.detector);
  TagScaleResult result;
  std::vector<double> sides;
  for (const auto& [id, list] : sightings) {
    if (int(list.size()) < options.min_views) continue;
    try {
      result.tags.push_back(Triangulate(id, list, rec, cameras));
      sides.push_back(result.tags.back().side);
    } catch (const Error&) {
      continue;  // seen from one place only
    }
  }
  if (sides.empty())
    throw Error("--align tags: no AprilTag (" + options.detector.family + ") was seen in " +
                std::to_string(options.min_views) + " or more registered frames from different "
                "places; drive past the boards, or align to odometry");
  std::vector<double> sorted = sides;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  result.metres_per_unit = options.tag_size / median;
  result.side_spread = (sorted.back() - sorted.front()) / median;
  return result;
}

}  // namespace slowmark
