// Synthetic images and recordings for the zone tests: each zone has its own palette and shapes,
// so that its hue, grey-level and SIFT features differ from the other zones'.
#pragma once

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/recording.h"

namespace slowmark::testing {

// A 240 x 80 image of zone `zone` (0..5): a background in the zone's hue, with random shapes
// of the zone's second hue; `seed` varies the shapes' positions.
inline cv::Mat ZoneImage(int zone, unsigned seed, int width = 240, int height = 80) {
  static const cv::Scalar kBack[] = {{40, 40, 200}, {200, 60, 30}, {40, 180, 40}, {30, 200, 220}, {200, 40, 200}, {120, 120, 120}};
  static const cv::Scalar kFore[] = {{20, 160, 250}, {250, 200, 90}, {10, 90, 20}, {250, 250, 250}, {90, 20, 90}, {10, 10, 10}};
  std::mt19937 rng(seed * 7919u + unsigned(zone) * 104729u + 1u);
  std::uniform_int_distribution<int> ux(0, width - 1), uy(0, height - 1), ur(3, 10);
  cv::Mat image(height, width, CV_8UC3, kBack[zone % 6]);
  for (int i = 0; i < 18; ++i) {
    const cv::Point p(ux(rng), uy(rng));
    if ((zone + i) % 2 == 0)
      cv::circle(image, p, ur(rng), kFore[zone % 6], -1);
    else
      cv::rectangle(image, cv::Rect(p.x, p.y, ur(rng) * 2, ur(rng)), kFore[zone % 6], -1);
  }
  cv::Mat noise(image.size(), CV_16SC3);
  cv::RNG(seed + 17u).fill(noise, cv::RNG::NORMAL, 0, 6);  // its own generator: the same image every time
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(image, CV_8UC3);
  return image;
}

// A recording of `per_zone` consecutive frames for each name of `zones`, in order.
inline void WriteZoneRecording(const std::filesystem::path& dir, const std::vector<std::string>& zones,
                               int per_zone, unsigned seed = 1) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(240, 80, 1.0);
  RecordingWriterOptions wo;
  wo.image_extension = ".png";
  RecordingWriter writer(dir, info, wo);
  std::vector<FrameRecord> frames;
  for (size_t z = 0; z < zones.size(); ++z)
    for (int i = 0; i < per_zone; ++i) {
      FrameRecord f;
      f.frame = long(frames.size());
      f.t = 0.2 * double(frames.size());
      f.zone = zones[z];
      f.image = writer.WriteImage(f.frame, ZoneImage(int(z), seed * 1000u + unsigned(f.frame)));
      frames.push_back(f);
    }
  writer.Commit(frames, false, true);
}

}  // namespace slowmark::testing
