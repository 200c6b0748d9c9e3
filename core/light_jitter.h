// A random change of light (docs/design.md §5): what a view or a frame would look like under
// another sky, for training-time photometric augmentation (the landmark SFA maps'
// LandmarkSfaOptions::light_jitter, localize/landmark_sfa.h).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace slowmark {

// `image` (8-bit, 1 or 3 channels) times a smooth gain field (3 x 3 gains in [0.55, 1.45],
// bicubic over the image: shade moving across it), then a gamma in [0.67, 1.5] on v / 255;
// 8-bit, saturated, the same size and type. Deterministic for a seed.
cv::Mat LightJitter(const cv::Mat& image, std::uint64_t seed);

}  // namespace slowmark
