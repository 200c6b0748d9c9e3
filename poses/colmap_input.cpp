#include "poses/colmap_input.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "core/geometry.h"
#include "core/reproject.h"

namespace slowmark {

namespace fs = std::filesystem;

void ColmapInputOptions::Check() const {
  if (views < 1 || views > 36) throw UsageError("--views must be in 1..36");
  if (!(view_fov > 0.1 && view_fov < 2.8))
    throw UsageError("--view-fov must be in (6, 160) degrees");
  if (views * view_fov < 2 * kPi * 0.999 && views > 1)
    throw UsageError("--views x --view-fov must cover the full circle (360 degrees) so that "
                     "neighbouring views overlap");
  if (jpeg_quality < 1 || jpeg_quality > 100) throw UsageError("--jpeg-quality must be 1..100");
}

std::string ColmapInput::ColmapParamsText() const {
  std::ostringstream s;
  s << std::setprecision(17);
  for (size_t i = 0; i < colmap_params.size(); ++i) s << (i ? "," : "") << colmap_params[i];
  return s.str();
}

CameraModel CutViewCamera(const CameraModel& from, double view_fov) {
  double pixels_per_rad = 0;
  if (from.type == CameraModelType::kPanorama)
    pixels_per_rad = from.PixelsPerRadian();
  else
    pixels_per_rad = from.fx;  // fisheye: about fx pixels per radian near the axis
  const int width = std::max(64, int(std::lround(view_fov * pixels_per_rad)));
  CameraModel view = CameraModel::Pinhole(width, width * 3 / 4, view_fov);
  if (from.type == CameraModelType::kPanorama) {
    // The top edge's middle is the view's highest latitude: keep it inside the panorama.
    const double half = 0.98 * 0.5 * from.vertical_fov;
    view.height = std::max(32, 2 * int(std::floor(view.fx * std::tan(half))));
    view.cy = 0.5 * view.height - 0.5;
  }
  return view;
}

namespace {

std::string ImageName(long frame, int view, const std::string& extension) {
  std::ostringstream s;
  s << std::setw(6) << std::setfill('0') << frame << "_" << view << extension;
  return s.str();
}

void LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  fs::copy_file(from, to, ec);
  if (ec) throw Error(to.string() + ": cannot link or copy " + from.string() + ": " + ec.message());
}

// COLMAP's parameters of a slowmark pinhole: pixel centres at +0.5. Square pixels without
// distortion become SIMPLE_RADIAL (one focal length, one radial term starting at 0), COLMAP's
// own default: on kitti_seq2 it gave 0.036 m median error against GPS/INS where PINHOLE (fx
// and fy refined apart) gave 0.058 m.
void SetColmapPinhole(const CameraModel& c, ColmapInput* input) {
  if (!c.HasDistortion() && std::abs(c.fx - c.fy) <= 1e-3 * c.fx) {
    input->colmap_model = "SIMPLE_RADIAL";
    input->colmap_params = {0.5 * (c.fx + c.fy), c.cx + 0.5, c.cy + 0.5, 0.0};
    return;
  }
  const std::vector<double> base = {c.fx, c.fy, c.cx + 0.5, c.cy + 0.5};
  input->colmap_params = base;
  if (!c.HasDistortion()) {
    input->colmap_model = "PINHOLE";
    return;
  }
  const auto& d = c.distortion;  // k1, k2, p1, p2, k3
  input->colmap_params.insert(input->colmap_params.end(), {d[0], d[1], d[2], d[3]});
  if (d[4] == 0) {
    input->colmap_model = "OPENCV";
  } else {
    input->colmap_model = "FULL_OPENCV";  // k1 k2 p1 p2 k3 k4 k5 k6
    input->colmap_params.insert(input->colmap_params.end(), {d[4], 0.0, 0.0, 0.0});
  }
}

ColmapInput LinkPinholeFrames(const Recording& rec, const fs::path& dir, Progress* progress) {
  ColmapInput input;
  input.camera = rec.info.camera;
  SetColmapPinhole(input.camera, &input);
  for (size_t i = 0; i < rec.frames.size(); ++i) {
    const fs::path source = rec.ImagePath(i);
    ColmapInputImage image;
    image.frame_index = i;
    image.name = ImageName(rec.frames[i].frame, 0, source.extension().string());
    image.robot_from_camera = rec.info.robot_from_camera;
    LinkOrCopy(source, dir / image.name);
    input.images.push_back(image);
    progress->Advance();
  }
  return input;
}

ColmapInput CutViews(const Recording& rec, const fs::path& dir, const ColmapInputOptions& options,
                     Progress* progress) {
  ColmapInput input;
  input.cut = true;
  input.views_per_frame = options.views;
  input.camera = CutViewCamera(rec.info.camera, options.view_fov);
  SetColmapPinhole(input.camera, &input);
  const double pitch =
      rec.info.camera.type == CameraModelType::kPanorama ? rec.info.camera.center_elevation : 0;
  std::vector<RemapTable> tables;
  std::vector<Eigen::Matrix3d> mountings;
  for (int v = 0; v < options.views; ++v) {
    mountings.push_back(ViewRotation(2 * kPi * v / options.views, pitch));
    tables.push_back(BuildRemapTable(rec.info.camera, rec.info.robot_from_camera, input.camera,
                                     mountings.back()));
  }
  for (size_t i = 0; i < rec.frames.size(); ++i)
    for (int v = 0; v < options.views; ++v)
      input.images.push_back({i, v, ImageName(rec.frames[i].frame, v, ".jpg"), mountings[v]});
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
  cv::parallel_for_(cv::Range(0, int(rec.frames.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const cv::Mat image = rec.LoadImage(size_t(i));
      for (int v = 0; v < options.views; ++v) {
        const fs::path path = dir / input.images[size_t(i) * options.views + v].name;
        if (!cv::imwrite(path.string(), ApplyRemapTable(image, tables[v]), params))
          throw Error(path.string() + ": cannot write the view");
      }
      progress->Advance();
    }
  });
  return input;
}

}  // namespace

ColmapInput PrepareColmapInput(const Recording& recording, const fs::path& image_dir,
                               const ColmapInputOptions& options,
                               const ProgressOptions& progress_options) {
  options.Check();
  if (fs::exists(image_dir) && !fs::is_empty(image_dir))
    throw Error(image_dir.string() + ": the COLMAP image folder must be empty");
  fs::create_directories(image_dir);
  const bool pinhole = recording.info.camera.type == CameraModelType::kPinhole;
  Progress progress(pinhole ? "linking images for COLMAP" : "cutting pinhole views for COLMAP",
                    long(recording.frames.size()), progress_options);
  ColmapInput input = pinhole ? LinkPinholeFrames(recording, image_dir, &progress)
                              : CutViews(recording, image_dir, options, &progress);
  progress.Finish();
  return input;
}

}  // namespace slowmark
