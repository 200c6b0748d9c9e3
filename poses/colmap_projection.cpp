#include "poses/colmap_projection.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace slowmark {

// Projection (COLMAP's camera_models.h formulas; u, v on the normalized plane z = 1).

namespace {

// Distortion offsets (du, dv) of the models with a polynomial or fisheye term.
Eigen::Vector2d Distortion(int model_id, const double* k, double u, double v) {
  const double u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
  switch (model_id) {
    case 2: return {u * k[0] * r2, v * k[0] * r2};                          // SIMPLE_RADIAL
    case 3: {                                                                // RADIAL
      const double radial = k[0] * r2 + k[1] * r2 * r2;
      return {u * radial, v * radial};
    }
    case 4: {                                                                // OPENCV
      const double radial = k[0] * r2 + k[1] * r2 * r2;
      return {u * radial + 2 * k[2] * uv + k[3] * (r2 + 2 * u2),
              v * radial + 2 * k[3] * uv + k[2] * (r2 + 2 * v2)};
    }
    case 5: {                                                                // OPENCV_FISHEYE
      const double r = std::sqrt(r2);
      if (r <= std::numeric_limits<double>::epsilon()) return {0, 0};
      const double theta = std::atan(r), t2 = theta * theta;
      const double theta_d = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
      return {u * theta_d / r - u, v * theta_d / r - v};
    }
    case 6: {                                                                // FULL_OPENCV
      const double r4 = r2 * r2, r6 = r4 * r2;
      const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) /
                            (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
      return {u * radial + 2 * k[2] * uv + k[3] * (r2 + 2 * u2) - u,
              v * radial + 2 * k[3] * uv + k[2] * (r2 + 2 * v2) - v};
    }
    default: return {0, 0};
  }
}

}  // namespace

bool ColmapCanProject(const std::string& model) {
  const auto info = FindColmapCameraModel(model);
  return info && info->id <= 6;
}

bool ProjectColmap(const ColmapCamera& camera, const Eigen::Vector3d& point_in_camera,
                   Eigen::Vector2d* pixel) {
  const auto info = FindColmapCameraModel(camera.model);
  if (!info || !ColmapCanProject(camera.model))
    throw Error("camera " + std::to_string(camera.camera_id) + ": ProjectColmap does not support "
                "the camera model '" + camera.model + "'");
  const std::string where = "camera " + std::to_string(camera.camera_id);
  if (static_cast<int>(camera.params.size()) != info->num_params)
    ThrowAt(where, 0, "params", camera.model + " needs " + std::to_string(info->num_params) + " parameters, got " +
                                    std::to_string(camera.params.size()));
  if (camera.width <= 0 || camera.height <= 0) ThrowAt(where, 0, "width", "image size must be positive");
  if (!(point_in_camera.z() > 0)) return false;
  const double u = point_in_camera.x() / point_in_camera.z();
  const double v = point_in_camera.y() / point_in_camera.z();
  const double* p = camera.params.data();
  // Models with one focal length: f, cx, cy, extra...; the others: fx, fy, cx, cy, extra...
  const bool one_focal = info->id == 0 || info->id == 2 || info->id == 3;
  const double fx = p[0], fy = one_focal ? p[0] : p[1];
  const double cx = one_focal ? p[1] : p[2], cy = one_focal ? p[2] : p[3];
  const Eigen::Vector2d d = Distortion(info->id, p + (one_focal ? 3 : 4), u, v);
  *pixel = Eigen::Vector2d(fx * (u + d.x()) + cx, fy * (v + d.y()) + cy);
  return pixel->allFinite();
}

Eigen::Vector2d SlowmarkPixelFromColmap(const Eigen::Vector2d& pixel_colmap) {
  return pixel_colmap - Eigen::Vector2d(0.5, 0.5);
}

ColmapReprojectionStats ReprojectionStats(const ColmapModel& model, uint32_t image_id) {
  const auto image_it = model.images.find(image_id);
  if (image_it == model.images.end())
    throw Error("COLMAP model: no image " + std::to_string(image_id));
  const ColmapImage& image = image_it->second;
  const auto camera_it = model.cameras.find(image.camera_id);
  if (camera_it == model.cameras.end())
    throw Error("COLMAP model: image " + std::to_string(image_id) + " names missing camera " +
                std::to_string(image.camera_id));
  ColmapReprojectionStats stats;
  double sum = 0, max = 0;
  for (size_t i = 0; i < image.point3d_ids.size() && i < image.points2d.size(); ++i) {
    if (image.point3d_ids[i] < 0) continue;
    const auto point_it = model.points.find(static_cast<uint64_t>(image.point3d_ids[i]));
    if (point_it == model.points.end())
      throw Error("COLMAP model: image " + std::to_string(image_id) + " names missing point " +
                  std::to_string(image.point3d_ids[i]));
    Eigen::Vector2d projected;
    if (!ProjectColmap(camera_it->second, image.PointInCamera(point_it->second.xyz), &projected)) {
      ++stats.behind_camera;
      continue;
    }
    const double error = (projected - image.points2d[i]).norm();
    sum += error;
    max = std::max(max, error);
    ++stats.observations;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  stats.mean_error = stats.observations ? sum / stats.observations : nan;
  stats.max_error = stats.observations ? max : nan;
  return stats;
}

double MeanReprojectionError(const ColmapModel& model, uint32_t image_id) {
  return ReprojectionStats(model, image_id).mean_error;
}

}  // namespace slowmark
