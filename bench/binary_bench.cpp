// Speed of the binary-code prior (issue 6, ICRA 2010 §II-B, §IV-G), Google Benchmark:
//   - code lookup: Hamming-ball lookup in the eq. (6) hash table vs a linear popcount scan vs
//     iterative sampling, for 10^3 .. 10^7 codes of 32 bits (radius 2);
//   - time per viewpoint of the particle filter (motion + perception + resampling + sensor
//     resetting + estimate) with 1,000 .. 100,000 particles on one core, on a 1D location-ID
//     map and on a 2D cell map (target: <= 1 ms with 10,000 particles; the paper: 83 ms);
//   - GIST and semantic-hashing encoding of one panorama.
// Run: build-bin/bin/binary_bench --benchmark_filter=... (see docs/binary_prior.md).
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <random>

#include "localize/binary/binary_map.h"
#include "localize/binary/code_index.h"
#include "localize/binary/gist.h"
#include "localize/binary/particle_filter.h"
#include "localize/binary/rbm.h"

namespace slowmark::binary {
namespace {

// Codes around 64 cluster centres (a garden has few distinct places), 32 bits.
const std::vector<Code>& Codes(long n) {
  static std::map<long, std::vector<Code>> cache;
  auto& codes = cache[n];
  if (codes.empty()) {
    std::mt19937_64 rng(1);
    std::vector<Code> centres(64);
    for (Code& c : centres) c = rng() & LowMask(32);
    std::bernoulli_distribution flip(0.1);
    codes.resize(size_t(n));
    for (Code& c : codes) {
      c = centres[rng() % 64];
      for (int b = 0; b < 32; ++b)
        if (flip(rng)) c ^= Code(1) << b;
    }
  }
  return codes;
}

Code Query(std::mt19937_64& rng, const std::vector<Code>& codes) {
  Code q = codes[rng() % codes.size()];
  return q ^ (Code(1) << (rng() % 32));
}

void BM_HammingBallLookup(benchmark::State& state) {
  const auto& codes = Codes(state.range(0));
  CodeIndexOptions o;  // 8 MB table
  CodeIndex index(o);
  for (size_t i = 0; i < codes.size(); ++i) index.Insert(codes[i], int(i));
  const FlipMaskTable masks(32, 2);
  std::mt19937_64 rng(2);
  std::vector<int> hits;
  long found = 0;
  for (auto _ : state) {
    hits.clear();
    index.Lookup(Query(rng, codes), 2, masks, &hits);
    found += long(hits.size());
  }
  state.counters["hits"] = double(found) / double(state.iterations());
}
BENCHMARK(BM_HammingBallLookup)->RangeMultiplier(10)->Range(1000, 10'000'000)->Unit(benchmark::kMicrosecond);

void BM_LinearPopcountScan(benchmark::State& state) {
  const auto& codes = Codes(state.range(0));
  std::mt19937_64 rng(2);
  long found = 0;
  for (auto _ : state) {
    const auto hits = LinearScan(codes, Query(rng, codes), 2);
    found += long(hits.size());
  }
  state.counters["hits"] = double(found) / double(state.iterations());
}
BENCHMARK(BM_LinearPopcountScan)->RangeMultiplier(10)->Range(1000, 10'000'000)->Unit(benchmark::kMicrosecond);

// Iterative sampling: 10 hits within radius 6 (or 100,000 draws).
void BM_IterativeSampling(benchmark::State& state) {
  const auto& codes = Codes(state.range(0));
  std::mt19937_64 rng(2);
  FastRandom random(3);
  long found = 0;
  for (auto _ : state) {
    const auto hits = IterativeSample(codes, Query(rng, codes), 6, 10, 100000, random);
    found += long(hits.size());
  }
  state.counters["hits"] = double(found) / double(state.iterations());
}
BENCHMARK(BM_IterativeSampling)->RangeMultiplier(10)->Range(1000, 10'000'000)->Unit(benchmark::kMicrosecond);

// A map like the experiments' (1,500 mapping frames of a 18 x 18 m garden, 32 bits).
BinaryMap MakeMap(bool cells) {
  std::mt19937_64 rng(4);
  std::vector<Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 1500; ++i) {
    codes.push_back(rng() & LowMask(32));
    pos.emplace_back(9 + 8 * std::cos(i * 0.004) + 0.5 * std::sin(i * 0.1),
                     9 + 8 * std::sin(i * 0.004) + 0.5 * std::cos(i * 0.13));
  }
  BinaryMapOptions o;
  return cells ? BinaryMap::FromCells(codes, pos, o) : BinaryMap::FromLocations(codes, pos, o);
}

void ViewpointBenchmark(benchmark::State& state, bool cells) {
  cv::setNumThreads(1);
  const BinaryMap map = MakeMap(cells);
  ParticleFilterOptions o;
  o.particles = int(state.range(0));
  ParticleFilter filter(map, o);
  std::mt19937_64 rng(5);
  MotionInput motion;
  motion.odometry_delta = Pose2{0.07, 0.0, 0.01};
  double sink = 0;
  for (auto _ : state) {
    const Code code = map.code(map.known_places()[rng() % map.known_places().size()]);
    filter.Step(motion, code);
    sink += filter.Estimate().x;
  }
  benchmark::DoNotOptimize(sink);
  state.counters["resamples"] = filter.resample_count();
}
void BM_ViewpointLocationIds(benchmark::State& state) { ViewpointBenchmark(state, false); }
void BM_ViewpointCells(benchmark::State& state) { ViewpointBenchmark(state, true); }
BENCHMARK(BM_ViewpointLocationIds)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ViewpointCells)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

void BM_GistPanorama(benchmark::State& state) {
  cv::setNumThreads(1);
  GistOptions o;
  o.sectors = int(state.range(0));
  const GistExtractor g(o);
  cv::Mat img(120, 720, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  for (auto _ : state) benchmark::DoNotOptimize(g.Compute(img));
}
BENCHMARK(BM_GistPanorama)->Arg(0)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_SemanticHashEncode(benchmark::State& state) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n;
  Eigen::MatrixXd x(300, 512);
  for (long i = 0; i < x.size(); ++i) x.data()[i] = n(rng);
  SemanticHashingOptions o;
  o.gaussian_rbm.epochs = o.binary_rbm.epochs = o.fine_tune.epochs = 1;
  const SemanticHasher h = SemanticHasher::Train(x, o);
  const Eigen::VectorXd v = x.row(0).transpose();
  for (auto _ : state) benchmark::DoNotOptimize(h.Encode(v));
}
BENCHMARK(BM_SemanticHashEncode)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slowmark::binary

BENCHMARK_MAIN();
