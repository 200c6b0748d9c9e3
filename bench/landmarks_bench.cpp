// Landmark detection speed (issue 4: <= 50 ms per frame for 3 landmarks at 1440 x 240 on one
// core), by stage, on frames decoded in memory: JPEG decoding, one HOG map of a whole frame,
// and the detector's DetectBest (pyramid + scan of every landmark). One thread (OpenCV's
// parallel_for_ off), as the target asks. bench/detect_speed.sh times the whole command line
// (`landmarks detect --threads 1`, decoding included) for comparisons between binaries.
//
//   build-bench/bin/landmarks_bench --recording REC --detector DET [--frames N] [benchmark flags]
//
// Example (the recordings of bench/landmarks_accuracy.py):
//   build-bench/bin/landmarks_bench --recording /tmp/lm/timing_rec --detector /tmp/lm/detector
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/recording.h"
#include "landmarks/detector.h"
#include "landmarks/hog.h"

namespace slowmark {
namespace {

struct Inputs {
  Recording recording;
  LandmarkDetector detector;
  std::vector<cv::Mat> frames;
};

Inputs& TheInputs() {
  static Inputs inputs;
  return inputs;
}

void DecodeJpeg(benchmark::State& state) {
  const Inputs& in = TheInputs();
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(in.recording.LoadImage(k++ % in.frames.size()));
  state.SetItemsProcessed(state.iterations());
}

void HogMapOfFrame(benchmark::State& state) {
  const Inputs& in = TheInputs();
  HogMap map;
  size_t k = 0;
  for (auto _ : state) {
    const cv::Mat& f = in.frames[k++ % in.frames.size()];
    ComputeHog(f, 4, true, &map);
    benchmark::DoNotOptimize(map.data.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void DetectBest(benchmark::State& state) {
  const Inputs& in = TheInputs();
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(in.detector.DetectBest(in.frames[k++ % in.frames.size()]));
  state.SetItemsProcessed(state.iterations());
  state.counters["landmarks"] = double(in.detector.models().size());
}

BENCHMARK(DecodeJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK(HogMapOfFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(DetectBest)->Unit(benchmark::kMillisecond)->MinTime(5.0);

// Takes --recording, --detector and --frames out of argv (the rest is Google Benchmark's).
bool ParseOwnFlags(int* argc, char** argv, std::string* recording, std::string* detector, int* frames) {
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const bool has_value = i + 1 < *argc;
    if (std::strcmp(argv[i], "--recording") == 0 && has_value) {
      *recording = argv[++i];
    } else if (std::strcmp(argv[i], "--detector") == 0 && has_value) {
      *detector = argv[++i];
    } else if (std::strcmp(argv[i], "--frames") == 0 && has_value) {
      *frames = std::atoi(argv[++i]);
    } else {
      argv[out++] = argv[i];
    }
  }
  *argc = out;
  return !recording->empty() && !detector->empty() && *frames > 0;
}

}  // namespace
}  // namespace slowmark

int main(int argc, char** argv) {
  std::string recording, detector;
  int frames = 100;
  if (!slowmark::ParseOwnFlags(&argc, argv, &recording, &detector, &frames)) {
    std::fprintf(stderr,
                 "usage: landmarks_bench --recording REC --detector DET [--frames N (default 100)] "
                 "[benchmark flags]\n");
    return 2;
  }
  try {
    slowmark::Inputs& in = slowmark::TheInputs();
    in.recording = slowmark::ReadRecording(recording);
    in.detector = slowmark::LandmarkDetector::Load(detector);
    for (size_t k = 0; k < in.recording.frames.size() && int(k) < frames; ++k)
      in.frames.push_back(in.recording.LoadImage(k));
  } catch (const slowmark::Error& e) {
    std::fprintf(stderr, "landmarks_bench: %s\n", e.what());
    return 1;
  }
  cv::setNumThreads(1);  // one core
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
