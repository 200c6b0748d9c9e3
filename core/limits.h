// The documented ranges and limits of slowmark's inputs (docs/formats.md, "Ranges and limits").
//
// Why: "finite" is not enough. A position of 1e308 m passes every isfinite() test and then
// turns a path length into inf; a box at x = 1e308 px made a one-step-at-a-time wrap loop
// forever; a count of 2^31 frames allocated gigabytes before the first frame. Readers and
// options' Check() compare against these constants and name the file, line and field (or the
// option) with the documented range. Each constant states its unit.
#pragma once

namespace slowmark {

// Positions in the world frame (truth and odometry x, y in frames.csv; scene and estimate
// coordinates): |value| <= kMaxPositionM, metres. A garden is at most a few hundred metres.
inline constexpr double kMaxPositionM = 1e4;

// Headings (yaw and odom_yaw in frames.csv): |yaw| <= kMaxAngleRad, radians (integrated
// odometry may hold many turns; headings are compared modulo 2 pi).
inline constexpr double kMaxAngleRad = 1e6;

// Times (t in frames.csv): |t| <= kMaxTimeS, seconds (Unix times of imported videos fit).
inline constexpr double kMaxTimeS = 1e11;

// Image sizes (camera width and height in recording.json): 1..kMaxImageSide pixels.
inline constexpr int kMaxImageSide = 100000;

// Box coordinates in pixels (labels.csv, truth.csv, anchors.csv, --box): |x|, |y|, w and h at
// most kMaxImageWidths image widths, or kMaxPixelCoordinate where the image size is not known
// to the reader (16 widths of the largest image).
inline constexpr double kMaxImageWidths = 16;
inline constexpr double kMaxPixelCoordinate = kMaxImageWidths * kMaxImageSide;  // 1.6e6 px

// Landmark offsets and sizes in anchor-box units (landmarks.json offset and size, --offset):
// |offset| <= kMaxAnchorUnits; 0 < size <= kMaxAnchorUnits.
inline constexpr double kMaxAnchorUnits = 1000;

// Counts of the options structs (each Check() and header comment states its own maximum; these
// are the shared ones).
inline constexpr int kMaxFrames = 1000000;       // frames one command renders or reads as a count
inline constexpr int kMaxThreads = 1024;         // worker threads (0 = all hardware threads)
inline constexpr int kMaxPermutations = 100000;  // random orders of the scaling experiment
inline constexpr int kMaxIterations = 1000000;   // iterations, epochs, rounds of an optimizer

}  // namespace slowmark
