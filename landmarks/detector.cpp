#include "landmarks/detector.h"

#include <string>
#include <vector>

#include "core/error.h"
#include "landmarks/box_refinement.h"
#include "landmarks/feature_pyramid.h"
#include "landmarks/window_search.h"

namespace slowmark {

using namespace detector;

LandmarkDetector::LandmarkDetector(DetectorOptions options, CameraModel camera, std::vector<LandmarkModel> models)
    : options_(std::move(options)), camera_(camera), models_(std::move(models)) {}

const LandmarkModel& LandmarkDetector::model(int landmark) const {
  for (const LandmarkModel& m : models_)
    if (m.id == landmark) return m;
  throw Error("detector: no model for landmark " + std::to_string(landmark));
}

std::vector<double> LandmarkDetector::LevelScales() const { return ScalesFor(models_, options_, camera_.height); }

std::vector<LandmarkDetection> LandmarkDetector::DetectBest(const cv::Mat& image) const {
  if (image.cols != camera_.width || image.rows != camera_.height)
    throw Error("detector: image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", the detector was trained on " + std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  const bool wrap = camera_.type == CameraModelType::kPanorama;
  const double pano_width = wrap ? camera_.width : 0.0;
  std::vector<const LandmarkModel*> models;
  for (const LandmarkModel& m : models_) models.push_back(&m);
  thread_local Pyramid pyramid;
  MakePyramid(image, LevelScales(), options_, wrap, models, LevelSet::kSearch, pyramid);
  std::vector<LandmarkDetection> out;
  for (const LandmarkModel& m : models_) {
    const Best best = BestWindow(m, pyramid, options_, pano_width, image.rows);
    if (!best.found) continue;
    const Box box = WithoutContext(m, RefineBox(m, image, best, options_, pano_width), pano_width);
    out.push_back({m.id, box, best.score, best.score >= m.threshold});
  }
  return out;
}

std::vector<LandmarkDetection> LandmarkDetector::Detect(const cv::Mat& image) const {
  std::vector<LandmarkDetection> all = DetectBest(image), accepted;
  for (const LandmarkDetection& d : all)
    if (d.accepted) accepted.push_back(d);
  return accepted;
}

}  // namespace slowmark
