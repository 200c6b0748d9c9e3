#include "anchors/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/limits.h"
#include "core/error.h"
#include "core/options.h"

namespace slowmark {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
};

const FamilyEntry* FindFamily(const std::string& name) {
  for (const auto& f : kFamilies)
    if (name == f.name) return &f;
  return nullptr;
}

Box BoxOf(const std::array<Eigen::Vector2d, 4>& c) {
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const auto& p : c) {
    x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
  }
  return {x0, y0, x1 - x0, y1 - y0};
}
}  // namespace

void AprilTagOptions::Check() const {
  CheckOption(FindFamily(family) != nullptr, "AprilTagOptions", "family",
              "must be tag36h11, tag25h9, tag16h5 or tagStandard41h12", family);
  CheckOption(decimation >= 1.0, "AprilTagOptions", "decimation", "must be >= 1", decimation);
  CheckOption(blur >= 0.0, "AprilTagOptions", "blur", "must be >= 0 px", blur);
  CheckOption(threads >= 1 && threads <= kMaxThreads, "AprilTagOptions", "threads", "must be 1..1024", threads);
  CheckOption(max_hamming >= 0 && max_hamming <= 2, "AprilTagOptions", "max_hamming", "must be 0..2", max_hamming);
  CheckOption(upsample >= 1 && upsample <= 4, "AprilTagOptions", "upsample", "must be 1..4", upsample);
  CheckOption(seam_pad_fraction >= 0 && seam_pad_fraction <= 0.5, "AprilTagOptions", "seam_pad_fraction",
              "must be in [0, 0.5]", seam_pad_fraction);
}

AprilTagDetector::AprilTagDetector(const AprilTagOptions& options) : options_(options) {
  options_.Check();
  family_ = FindFamily(options_.family)->create();
  detector_ = apriltag_detector_create();
  apriltag_detector_add_family_bits(detector_, family_, options_.max_hamming);
  detector_->quad_decimate = float(options_.decimation);
  detector_->quad_sigma = float(options_.blur);
  detector_->nthreads = options_.threads;
  detector_->refine_edges = options_.refine_edges ? 1 : 0;
}

AprilTagDetector::~AprilTagDetector() {
  apriltag_detector_destroy(detector_);
  FindFamily(options_.family)->destroy(family_);
}

std::vector<AnchorDetection> AprilTagDetector::Detect(const cv::Mat& image, bool panorama) const {
  if (image.empty()) throw Error("AprilTagDetector: empty image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 1 && image.depth() == CV_8U) {
    grey = image;
  } else {
    throw Error("AprilTagDetector: expected an 8-bit grey or BGR image");
  }
  const int width = grey.cols;
  const int pad = panorama ? int(options_.seam_pad_fraction * width) : 0;
  cv::Mat padded;
  if (pad > 0) {
    cv::hconcat(grey, grey.colRange(0, pad), padded);
  } else {
    padded = grey.isContinuous() ? grey : grey.clone();
  }
  if (options_.upsample > 1)
    cv::resize(padded, padded, cv::Size(), options_.upsample, options_.upsample, cv::INTER_LINEAR);
  const double scale = 1.0 / options_.upsample;
  std::vector<AnchorDetection> found;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    image_u8_t im{padded.cols, padded.rows, int(padded.step), padded.data};
    zarray_t* detections = apriltag_detector_detect(detector_, &im);
    for (int i = 0; i < zarray_size(detections); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(detections, i, &det);
      if (det->decision_margin < options_.min_decision_margin) continue;
      AnchorDetection a;
      a.id = det->id;
      a.score = det->decision_margin;
      // Back to the original image in slowmark's convention (core/camera.h: pixel centres at
      // integers, pixel (0,0) covers [-0.5,0.5)^2). Write e for "edge" coordinates, where pixel
      // (0,0) covers [0,1)^2, so e = u + 0.5 for slowmark's u.
      //  - libapriltag's p[k] are edge coordinates of the image it is given (the upsampled one):
      //    apriltag_quad_thresh.c adds 0.5 to pixel indices ("adjust for pixel center bias"),
      //    refine_edges samples pixel floor(x), and decimation by an integer f (pixel i of the
      //    decimated image is pixel f*i of the full one) is undone in apriltag.c with
      //    e = (e_d - 0.5) * f + 0.5, the edge coordinate of the same point. So p[k] is in the
      //    upsampled image's edge coordinates whatever the decimation.
      //  - cv::resize by U (INTER_LINEAR) puts upsampled pixel j's centre at original
      //    u = (j + 0.5) / U - 0.5, i.e. e = e_up / U: edge coordinates scale by 1/U exactly.
      //  So u = p * (1/U) - 0.5 (not (p + 0.5) / U - 0.5, which treats p as integer-centred:
      //  +0.5 px at U = 1, +0.25 px at U = 2).
      for (int k = 0; k < 4; ++k)
        a.corners[k] = Eigen::Vector2d(det->p[k][0] * scale - 0.5, det->p[k][1] * scale - 0.5);
      found.push_back(a);
    }
    apriltag_detections_destroy(detections);
  }
  // Panorama: bring every detection to x in [0, width); drop the copy of a tag seen twice
  // (once near the left edge, once in the pad). Only there: on a pinhole image two detections
  // of one id are two tags (libapriltag already drops overlapping detections of one id), and a
  // copy coincides in x and y, so tags of one id stacked in a column are kept.
  std::vector<AnchorDetection> out;
  for (AnchorDetection& a : found) {
    a.box = BoxOf(a.corners);
    if (pad > 0 && a.box.x >= width) {
      for (auto& c : a.corners) c.x() -= width;
      a.box.x -= width;
    }
    bool duplicate = false;
    if (pad > 0) {
      for (AnchorDetection& b : out) {
        if (b.id == a.id && std::abs(b.box.CenterX() - a.box.CenterX()) < 0.5 * std::max(a.box.w, 1.0) &&
            std::abs(b.box.CenterY() - a.box.CenterY()) < 0.5 * std::max(a.box.h, 1.0)) {
          duplicate = true;
          if (a.score > b.score) b = a;
          break;
        }
      }
    }
    if (!duplicate) out.push_back(a);
  }
  return out;
}

}  // namespace slowmark
