// Speed of bag-of-words zone recognition (issue 27, ICRA 2007), Google Benchmark, one core:
//   - nearest-word search against the number of words, the exact tree index
//     (localize/zones/word_index.h) against the paper's linear scan, 10^3 .. 10^6 words, for
//     SIFT (128 values, L2) and hue histograms (16 bins, χ²), at the default thresholds;
//   - one image's localization cost at the recording's size: feature extraction, word lookup and
//     the first-level votes; and a whole decision (up to 10 images, stopping when decided).
// Words: real features of the recording's frames, each copied with a small jitter until there
// are n (a garden's words at that dictionary size look like its features); queries: features
// of other frames. Needs ZONES_BENCH_RECORDING (a recording, e.g. big at 1440 x 240) and
// ZONES_BENCH_MODEL (a zone model learned on another recording of the same garden);
// bench/zones_accuracy.py sets both. Run: zones_bench --benchmark_filter=...
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <random>

#include "core/recording.h"
#include "localize/zones/zone_model.h"

namespace slowmark::zones {
namespace {

const char* Env(const char* name) {
  const char* v = std::getenv(name);
  if (!v) {
    std::cerr << "zones_bench: set " << name << " (see the header of bench/zones_bench.cpp)\n";
    std::exit(2);
  }
  return v;
}

const Recording& BenchRecording() {
  static const Recording rec = ReadRecording(Env("ZONES_BENCH_RECORDING"));
  return rec;
}

const ZoneModel& BenchModel() {
  static const ZoneModel model = ZoneModel::Load(Env("ZONES_BENCH_MODEL"));
  return model;
}

// Features of frames first, first + step, ... (count frames).
std::vector<ImageFeatures> FramesFeatures(size_t first, size_t count, size_t step) {
  const Recording& rec = BenchRecording();
  ZoneFeatureExtractor extractor(BenchModel().options().features);
  std::vector<ImageFeatures> out(count);
  for (size_t i = 0; i < count; ++i)
    extractor.Extract(rec.LoadImage((first + i * step) % rec.frames.size()), &out[i]);
  return out;
}

// All features of a space in `images`, flat.
std::vector<float> Pool(const std::vector<ImageFeatures>& images, Space space) {
  std::vector<float> pool;
  for (const ImageFeatures& f : images) pool.insert(pool.end(), f.values[int(space)].begin(), f.values[int(space)].end());
  return pool;
}

struct SearchData {
  WordIndex index;
  std::vector<float> queries;
  float radius;
};

const SearchData& Data(Space space, long n) {
  static std::map<std::pair<int, long>, std::unique_ptr<SearchData>> cache;
  auto& slot = cache[{int(space), n}];
  if (slot) return *slot;
  static const std::vector<ImageFeatures> source = FramesFeatures(0, 40, 7);
  static const std::vector<ImageFeatures> queries = FramesFeatures(3, 10, 7);  // never a source frame
  const int dims = SpaceDims(space);
  const std::vector<float> pool = Pool(source, space);
  const size_t pool_n = pool.size() / size_t(dims);
  std::mt19937 rng(7);
  std::normal_distribution<float> jitter(0.f, space == Space::kSift ? 0.02f : 0.004f);
  std::vector<float> words(size_t(n) * size_t(dims));
  for (long i = 0; i < n; ++i) {
    const float* f = pool.data() + (size_t(rng()) % pool_n) * size_t(dims);
    for (int d = 0; d < dims; ++d) words[size_t(i) * size_t(dims) + size_t(d)] = std::max(0.f, f[d] + jitter(rng));
  }
  const double threshold = BenchModel().options().dictionary.Threshold(space);
  slot = std::make_unique<SearchData>(SearchData{WordIndex(dims, SpaceMetric(space)), Pool(queries, space),
                                                 float(MetricRadius(SpaceMetric(space), threshold))});
  slot->index.AddAll(words.data(), int(n));
  return *slot;
}

template <bool kTree>
void BM_WordSearch(benchmark::State& state) {
  const Space space = Space(state.range(0));
  const SearchData& data = Data(space, state.range(1));
  const int dims = SpaceDims(space);
  const size_t nq = data.queries.size() / size_t(dims);
  size_t q = 0;
  long found = 0;
  for (auto _ : state) {
    const float* query = data.queries.data() + (q++ % nq) * size_t(dims);
    const NearestWord w = kTree ? data.index.Nearest(query, data.radius) : data.index.NearestLinear(query, data.radius);
    found += w.id >= 0;
    benchmark::DoNotOptimize(w);
  }
  state.counters["found"] = double(found) / double(state.iterations());
  state.SetLabel(SpaceName(space));
}

void SearchArgs(benchmark::internal::Benchmark* b) {
  for (int space : {int(Space::kSift), int(Space::kHue)})
    for (long n : {1000L, 10000L, 100000L, 1000000L}) b->Args({space, n});
}
BENCHMARK_TEMPLATE(BM_WordSearch, true)->Name("BM_WordSearch/tree")->Apply(SearchArgs)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_WordSearch, false)->Name("BM_WordSearch/linear")->Apply(SearchArgs)->Unit(benchmark::kMicrosecond);

// One image: decode excluded (the image is in memory), features, words, first-level votes.
void BM_LocalizeOneImage(benchmark::State& state) {
  const Recording& rec = BenchRecording();
  const ZoneModel& model = BenchModel();
  ZoneFeatureExtractor extractor(model.options().features);
  std::vector<cv::Mat> images;
  for (size_t i = 0; i < 8; ++i) images.push_back(rec.LoadImage((i * 97) % rec.frames.size()));
  ImageFeatures f;
  ImageWords w;
  VoteScratch scratch;
  VotingOptions voting;
  voting.max_images = 1;
  size_t k = 0;
  for (auto _ : state) {
    extractor.Extract(images[k++ % images.size()], &f);
    model.FindWords(f, &w);
    benchmark::DoNotOptimize(model.Localize({&w}, voting, &scratch));
  }
  state.SetLabel(std::to_string(images[0].cols) + "x" + std::to_string(images[0].rows) + ", " +
                 std::to_string(model.WordCount()) + " words");
}
BENCHMARK(BM_LocalizeOneImage)->Unit(benchmark::kMillisecond);

// A whole decision from frame k: up to 10 images (this frame and the next ones), each
// extracted and looked up only when the vote still needs it.
void BM_WholeDecision(benchmark::State& state) {
  const Recording& rec = BenchRecording();
  const ZoneModel& model = BenchModel();
  ZoneFeatureExtractor extractor(model.options().features);
  const size_t starts = 6;
  std::vector<std::vector<cv::Mat>> windows(starts);
  for (size_t s = 0; s < starts; ++s)
    for (size_t i = 0; i < 10; ++i) windows[s].push_back(rec.LoadImage((s * 211 + i) % rec.frames.size()));
  ImageFeatures f;
  ImageWords w;
  VoteScratch scratch;
  const VotingOptions voting;
  size_t k = 0;
  long images = 0;
  for (auto _ : state) {
    TwoStageVote vote(model.Dictionaries(), int(model.zones().size()), voting, &scratch);
    for (const cv::Mat& image : windows[k++ % starts]) {
      extractor.Extract(image, &f);
      model.FindWords(f, &w);
      if (vote.Add(w)) break;
    }
    images += vote.decision().images_used;
  }
  state.counters["images"] = double(images) / double(state.iterations());
}
BENCHMARK(BM_WholeDecision)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slowmark::zones

BENCHMARK_MAIN();
