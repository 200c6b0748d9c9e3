// The temporal filter's cost per frame (issue 26 target: <= 0.2 ms at the default particle
// count): one Step with an odometry increment and three landmark estimates, with and without
// the binary-code likelihood of a 1,500-place cell map (32 bits, like bench/binary_bench.cpp's).
// Results: docs/results/localize_filter.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "localize/binary/binary_map.h"
#include "localize/temporal_filter.h"

namespace slowmark {
namespace {

binary::BinaryMap MakeMap() {
  std::mt19937_64 rng(4);
  std::vector<binary::Code> codes;
  std::vector<Eigen::Vector2d> pos;
  for (int i = 0; i < 1500; ++i) {
    codes.push_back(rng() & binary::LowMask(32));
    pos.emplace_back(9 + 8 * std::cos(i * 0.004) + 0.5 * std::sin(i * 0.1),
                     9 + 8 * std::sin(i * 0.004) + 0.5 * std::cos(i * 0.13));
  }
  return binary::BinaryMap::FromCells(codes, pos, binary::BinaryMapOptions());
}

size_t NearestPlace(const binary::BinaryMap& map, const Pose2& p) {
  size_t best = map.known_places().front();
  for (size_t place : map.known_places())
    if ((map.position(place) - Eigen::Vector2d(p.x, p.y)).norm() < (map.position(best) - Eigen::Vector2d(p.x, p.y)).norm())
      best = place;
  return best;
}

// The robot drives the map's 8 m circle at 0.07 m per frame; three landmark estimates per frame
// with 0.3 m noise (σ 0.35 m), one of them 5 m off every tenth frame; with codes, the code of
// the mapped place nearest the truth.
void StepBenchmark(benchmark::State& state, bool codes) {
  const binary::BinaryMap map = MakeMap();
  TemporalFilterOptions o;
  o.particles = int(state.range(0));
  TemporalFilter filter(o, codes ? &map : nullptr);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.3);
  FilterFrame frame;
  frame.measurements.reserve(8);
  Pose2 truth{17, 9, kPi / 2};
  long k = 0;
  double sink = 0;
  for (auto _ : state) {
    state.PauseTiming();
    truth.x += 0.07 * std::cos(truth.yaw);
    truth.y += 0.07 * std::sin(truth.yaw);
    truth.yaw = WrapAngle(truth.yaw + 0.07 / 8);
    frame.odometry = truth;
    frame.measurements.clear();
    for (int m = 0; m < 3; ++m) {
      const double out = (m == 0 && k % 10 == 0) ? 5.0 : 0.0;
      frame.measurements.push_back({Eigen::Vector2d(truth.x + out + noise(rng), truth.y + noise(rng)), 0.35});
    }
    if (codes) frame.code = map.code(NearestPlace(map, truth));
    ++k;
    state.ResumeTiming();
    const auto e = filter.Step(frame);
    sink += e ? e->robot_in_world.x : 0;
  }
  benchmark::DoNotOptimize(sink);
  state.counters["particles"] = double(o.particles);
}

void BM_TemporalFilterStep(benchmark::State& state) { StepBenchmark(state, false); }
void BM_TemporalFilterStepWithCodes(benchmark::State& state) { StepBenchmark(state, true); }
BENCHMARK(BM_TemporalFilterStep)->Arg(TemporalFilterOptions().particles)->Arg(5000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TemporalFilterStepWithCodes)->Arg(TemporalFilterOptions().particles)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slowmark

BENCHMARK_MAIN();
