// Speed of bag-of-words zone recognition (issue 27, ICRA 2007), Google Benchmark, one core:
//   - nearest-word search against the number of words, the exact tree index
//     (localize/zones/word_index.h) and the approximate k-d forest (the model's search options)
//     against the paper's linear scan, 10^3 .. 10^6 words, for SIFT (128 values, L2) and hue
//     histograms (16 bins, χ²), at the default thresholds; the forest's counter "recall" is the
//     share of its first 200 queries with a word within the radius for which it answers the
//     exact search's word;
//   - one image's localization cost at the recording's size: feature extraction, word lookup and
//     the first-level votes; and a whole decision (up to 10 images, stopping when decided);
//   - where that cost goes: the feature extraction alone, and the word lookup of one space.
// Words: real features of the recording's frames, each copied with a small jitter until there
// are n (a garden's words at that dictionary size look like its features); queries: features
// of other frames. Needs ZONES_BENCH_RECORDING (a recording, e.g. big at 1440 x 240) and
// ZONES_BENCH_MODEL (a zone model learned on another recording of the same garden);
// bench/zones_accuracy.py sets both. Run: zones_bench --benchmark_filter=...
#include <benchmark/benchmark.h>

#include <algorithm>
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

// The model with the exact search (the index before the forest), for comparing in one run.
const ZoneModel& ExactModel() {
  static const ZoneModel model = BenchModel().WithSearch(WordSearchOptions{});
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
  WordIndex index;   // exact (vantage-point trees)
  WordIndex forest;  // the model's search options
  std::vector<float> queries;
  float radius;
  double recall = 0;  // forest against exact on the first queries that have a word
};

constexpr size_t kRecallQueries = 200;

double Recall(const SearchData& d, int dims) {
  long with_word = 0, same = 0;
  for (size_t q = 0; q < std::min(kRecallQueries, d.queries.size() / size_t(dims)); ++q) {
    const float* query = d.queries.data() + q * size_t(dims);
    const int exact = d.index.Nearest(query, d.radius).id;
    if (exact < 0) continue;
    ++with_word;
    same += d.forest.Nearest(query, d.radius).id == exact;
  }
  return with_word > 0 ? double(same) / double(with_word) : 1.0;
}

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
  WordSearchOptions search = BenchModel().options().search;
  if (search.forest_trees == 0) search = ZoneModelOptions{}.search;  // a model with the exact search: the default forest
  slot = std::make_unique<SearchData>(SearchData{WordIndex(dims, SpaceMetric(space)),
                                                 WordIndex(dims, SpaceMetric(space), search), Pool(queries, space),
                                                 float(MetricRadius(SpaceMetric(space), threshold))});
  slot->index.AddAll(words.data(), int(n));
  slot->forest.AddAll(words.data(), int(n));
  slot->recall = Recall(*slot, dims);
  return *slot;
}

enum class Method { kTree, kLinear, kForest };

template <Method kMethod>
void BM_WordSearch(benchmark::State& state) {
  const Space space = Space(state.range(0));
  const SearchData& data = Data(space, state.range(1));
  const int dims = SpaceDims(space);
  const size_t nq = data.queries.size() / size_t(dims);
  size_t q = 0;
  long found = 0;
  for (auto _ : state) {
    const float* query = data.queries.data() + (q++ % nq) * size_t(dims);
    const NearestWord w = kMethod == Method::kTree     ? data.index.Nearest(query, data.radius)
                          : kMethod == Method::kLinear ? data.index.NearestLinear(query, data.radius)
                                                       : data.forest.Nearest(query, data.radius);
    found += w.id >= 0;
    benchmark::DoNotOptimize(w);
  }
  state.counters["found"] = double(found) / double(state.iterations());
  if (kMethod == Method::kForest) state.counters["recall"] = data.recall;
  state.SetLabel(SpaceName(space));
}

void SearchArgs(benchmark::internal::Benchmark* b) {
  for (int space : {int(Space::kSift), int(Space::kHue)})
    for (long n : {1000L, 10000L, 100000L, 1000000L}) b->Args({space, n});
}
BENCHMARK_TEMPLATE(BM_WordSearch, Method::kTree)->Name("BM_WordSearch/tree")->Apply(SearchArgs)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_WordSearch, Method::kLinear)->Name("BM_WordSearch/linear")->Apply(SearchArgs)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_WordSearch, Method::kForest)->Name("BM_WordSearch/forest")->Apply(SearchArgs)->Unit(benchmark::kMicrosecond);

// Where one image's cost goes: the features alone (histograms and SIFT).
void BM_ExtractFeatures(benchmark::State& state) {
  const Recording& rec = BenchRecording();
  ZoneFeatureExtractor extractor(BenchModel().options().features);
  std::vector<cv::Mat> images;
  for (size_t i = 0; i < 8; ++i) images.push_back(rec.LoadImage((i * 97) % rec.frames.size()));
  ImageFeatures f;
  size_t k = 0;
  long sift = 0;
  for (auto _ : state) {
    extractor.Extract(images[k++ % images.size()], &f);
    sift += f.Count(Space::kSift);
    benchmark::DoNotOptimize(f);
  }
  state.counters["sift_features"] = double(sift) / double(state.iterations());
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

// ... and the word lookup of one space's features of one image, in the model's dictionary.
void BM_FindWords(benchmark::State& state) {
  const Space space = Space(state.range(0));
  const ZoneModel& model = BenchModel();
  static const std::vector<ImageFeatures> images = FramesFeatures(5, 8, 97);
  const Dictionary& d = (state.range(1) == 0 ? model : ExactModel()).dictionary(space);
  size_t k = 0;
  for (auto _ : state) {
    const ImageFeatures& f = images[k++ % images.size()];
    for (int i = 0; i < f.Count(space); ++i) benchmark::DoNotOptimize(d.Find(f.Feature(space, i)));
  }
  state.SetLabel(std::string(SpaceName(space)) + ", " + std::to_string(d.size()) + " words, " +
                 (d.index().search().forest_trees > 0 ? "forest" : "exact") + " search");
}
BENCHMARK(BM_FindWords)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

// One image: decode excluded (the image is in memory), features, words, first-level votes;
// argument 0: the model's own search, 1: the exact search on the same words.
void BM_LocalizeOneImage(benchmark::State& state) {
  const Recording& rec = BenchRecording();
  const ZoneModel& model = state.range(0) == 0 ? BenchModel() : ExactModel();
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
                 std::to_string(model.WordCount()) + " words, " +
                 (model.options().search.forest_trees > 0 ? "forest" : "exact") + " search");
}
BENCHMARK(BM_LocalizeOneImage)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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
