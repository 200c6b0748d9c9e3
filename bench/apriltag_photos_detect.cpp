// Accuracy experiment helper (issue 23 §4): every AprilTag that slowmark's anchors layer finds
// in every frame of a recording, with its four corners.
//
// Why this exists: anchors.csv keeps one row per (frame, id) (anchors/anchors_csv.h), the best
// decision margin, so `slowmark anchors` cannot show a photo with many tags of one id, such as
// libapriltag's umich test photos (all id 0). This program calls the same detector
// (anchors/apriltag_detector.h) on the same images (Recording::LoadImage, 8-bit BGR, as
// `slowmark anchors` does) and prints every detection; bench/apriltag_photos.py compares them
// with the references.
//
// Usage: apriltag_photos_detect RECORDING [--decimation D] [--upsample U] [--min-margin M]
//        [--family F] [--max-hamming H] [--no-refine-edges]   (defaults: AprilTagOptions'
//        defaults; the flags are `slowmark anchors`' own)
// Output (stdout): CSV "frame,id,score,corners", corners "x0 y0 x1 y1 x2 y2 x3 y3" in pixels
// exactly as AnchorDetection::corners holds them (the detector's order and pixel convention).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "anchors/apriltag_detector.h"
#include "core/recording.h"

using namespace slowmark;

namespace {
int Usage() {
  std::fprintf(stderr,
               "usage: apriltag_photos_detect RECORDING [--decimation D] [--upsample U] "
               "[--min-margin M] [--family F] [--max-hamming H] [--no-refine-edges]\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") return Usage();
  try {
    AprilTagOptions options;
    options.threads = 1;
    for (int i = 2; i < argc; i += 2) {
      const std::string flag = argv[i];
      if (flag == "--no-refine-edges") {
        options.refine_edges = false;
        --i;
        continue;
      }
      if (i + 1 >= argc) return Usage();
      const char* value = argv[i + 1];
      if (flag == "--decimation") options.decimation = std::atof(value);
      else if (flag == "--upsample") options.upsample = std::atoi(value);
      else if (flag == "--min-margin") options.min_decision_margin = std::atof(value);
      else if (flag == "--family") options.family = value;
      else if (flag == "--max-hamming") options.max_hamming = std::atoi(value);
      else return Usage();
    }
    const Recording recording = ReadRecording(argv[1]);
    const bool panorama = recording.info.camera.type == CameraModelType::kPanorama;
    const AprilTagDetector detector(options);
    std::printf("frame,id,score,corners\n");
    for (size_t i = 0; i < recording.frames.size(); ++i) {
      for (const AnchorDetection& d : detector.Detect(recording.LoadImage(i), panorama)) {
        std::printf("%ld,%d,%.3f,", recording.frames[i].frame, d.id, d.score);
        for (int k = 0; k < 4; ++k)
          std::printf("%s%.4f %.4f", k ? " " : "", d.corners[size_t(k)].x(), d.corners[size_t(k)].y());
        std::printf("\n");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apriltag_photos_detect: %s\n", e.what());
    return 1;
  }
  return 0;
}
