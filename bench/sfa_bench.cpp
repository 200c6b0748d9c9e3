// Speed of the sfa layer (issue 3, "Performance"): train the default 4-layer network on 5,000
// views of 120 × 120 and execute it on 1,000 views; report time and peak memory.
//
//   sfa_bench [google-benchmark flags]      run the benchmarks
//   sfa_bench --export=DIR                  write the views, slowmark's features and timings
//                                           for bench/sfa_mdp_speed.py (the same network in MDP)
// Environment: SLOWMARK_BENCH_TRAIN_VIEWS (default 5000), SLOWMARK_BENCH_TEST_VIEWS (1000),
// SLOWMARK_BENCH_NOISE=0 trains without training noise (what --export uses, so MDP, which
// adds its NoiseNode noise also at execution, can be compared output for output).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/sfa_bench_views.h"
#include "core/progress.h"
#include "core/atomic_file.h"
#include "sfa/hierarchy.h"
#include "core/parallel_for.h"
#include "sfa/regression.h"

namespace slowmark::sfa::bench {
namespace {

int EnvInt(const char* name, int fallback) {
  const char* value = std::getenv(name);
  return value ? std::atoi(value) : fallback;
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

HierarchyOptions BenchOptions(bool noise) {
  HierarchyOptions options;  // the default network for 120 × 120 views
  DefaultProgressOptions().quiet = true;
  if (!noise)
    for (auto& layer : options.layers) layer.node.noise_std = 0.0;
  return options;
}

const BenchViews& TrainViews() {
  static const BenchViews views = MakeBenchViews(EnvInt("SLOWMARK_BENCH_TRAIN_VIEWS", 5000), 120, 1);
  return views;
}
const BenchViews& TestViews() {
  static const BenchViews views = MakeBenchViews(EnvInt("SLOWMARK_BENCH_TEST_VIEWS", 1000), 120, 2);
  return views;
}
bool NoiseOn() { return EnvInt("SLOWMARK_BENCH_NOISE", 1) != 0; }

const HierarchicalNetwork& TrainedNetwork() {
  static const HierarchicalNetwork net = TrainHierarchy(InMemoryViews({TrainViews().views}), BenchOptions(NoiseOn()));
  return net;
}

void BM_SfaTrainDefaultNetwork(benchmark::State& state) {
  const auto& views = TrainViews();
  HierarchyOptions options = BenchOptions(NoiseOn());
  options.threads = int(state.range(0));
  for (auto _ : state) {
    HierarchicalNetwork net = TrainHierarchy(InMemoryViews({views.views}), options);
    benchmark::DoNotOptimize(net);
  }
  state.counters["views"] = double(views.views.size());
  state.counters["views_per_s"] = benchmark::Counter(double(views.views.size()), benchmark::Counter::kIsRate);
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_SfaTrainDefaultNetwork)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_SfaExecuteDefaultNetwork(benchmark::State& state) {
  const HierarchicalNetwork& net = TrainedNetwork();
  const auto& views = TestViews();
  for (auto _ : state) {
    RowMatrix features = net.Execute(views.views, int(state.range(0)));
    benchmark::DoNotOptimize(features.data());
  }
  state.SetItemsProcessed(state.iterations() * long(views.views.size()));
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_SfaExecuteDefaultNetwork)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The regression stage of map (issue 28's "measure each step"): λ by 5-fold cross-validation
// over the 9-value grid, for the default candidates (16 features cubic: 969 expanded
// dimensions; 16 quadratic: 153), on smooth synthetic features of a path. Argument: samples.
void BM_TrainRegressor(benchmark::State& state, int degree) {
  const long n = long(state.range(0));
  RowMatrix features(n, 16), targets(n, 2);
  for (long i = 0; i < n; ++i) {
    const double t = 0.01 * double(i);
    targets(i, 0) = 5.0 + 4.0 * std::sin(0.7 * t);
    targets(i, 1) = 4.0 + 3.0 * std::cos(0.3 * t);
    for (int k = 0; k < 16; ++k) features(i, k) = std::sin((k + 1) * 0.37 * t + k) + 0.05 * std::cos(13.0 * t * (k + 1));
  }
  RegressionOptions options;
  options.num_features = 16;
  options.degree = degree;
  for (auto _ : state) {
    RegressionReport report;
    RidgeRegressor model = TrainRegressor(features, targets, options, &report);
    benchmark::DoNotOptimize(model);
    state.counters["validation_median_m"] = report.validation_median_error;
  }
}
BENCHMARK_CAPTURE(BM_TrainRegressor, cubic, 3)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TrainRegressor, quadratic, 2)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime();

void WriteViews(const std::string& path, const BenchViews& views) {
  std::string bytes;
  for (const auto& v : views.views) bytes.append(reinterpret_cast<const char*>(v.data), v.total());
  WriteFileAtomic(path, bytes);
}

void WriteMatrix(const std::string& path, const RowMatrix& m) {
  WriteFileAtomic(path, std::string(reinterpret_cast<const char*>(m.data()), size_t(m.size()) * sizeof(double)));
}

// Every layer's output for the first test views, as (views) × (fields · channels), fields in
// row-major grid order and channels innermost (the layout of MDP's CloneLayer output).
void WriteLayerOutputs(const std::string& dir, const HierarchicalNetwork& net, const BenchViews& test) {
  const int count = std::min<int>(50, int(test.views.size()));
  const std::vector<cv::Mat> views(test.views.begin(), test.views.begin() + count);
  for (int l = 1; l <= net.num_layers(); ++l) {
    const RowMatrix grid = net.ExecuteLayers(views, l, 0);
    const int channels = int(grid.cols()), fields = int(grid.rows()) / count;
    RowMatrix out(count, Eigen::Index(fields) * channels);
    for (int b = 0; b < count; ++b)
      for (int p = 0; p < fields; ++p) out.block(b, Eigen::Index(p) * channels, 1, channels) = grid.row(Eigen::Index(p) * count + b);
    WriteMatrix(dir + "/slowmark_layer" + std::to_string(l) + ".f64", out);
  }
}

// Trains and executes once, timed, and writes everything sfa_mdp_speed.py needs.
int Export(const std::string& dir) {
  const auto& train = TrainViews();
  const auto& test = TestViews();
  WriteViews(dir + "/views_train.u8", train);
  WriteViews(dir + "/views_test.u8", test);
  const HierarchyOptions options = BenchOptions(false);
  const double c0 = CpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  const HierarchicalNetwork net = TrainHierarchy(InMemoryViews({train.views}), options);
  const auto t1 = std::chrono::steady_clock::now();
  const double c1 = CpuSeconds();
  const RowMatrix features = net.Execute(test.views);
  const auto t2 = std::chrono::steady_clock::now();
  const double c2 = CpuSeconds();
  WriteMatrix(dir + "/slowmark_test_features.f64", features);
  WriteLayerOutputs(dir, net, test);
  RowMatrix positions(long(test.positions.size()), 2);
  for (size_t i = 0; i < test.positions.size(); ++i) positions.row(long(i)) << test.positions[i].x, test.positions[i].y;
  WriteMatrix(dir + "/test_positions.f64", positions);
  RowMatrix train_positions(long(train.positions.size()), 2);
  for (size_t i = 0; i < train.positions.size(); ++i)
    train_positions.row(long(i)) << train.positions[i].x, train.positions[i].y;
  WriteMatrix(dir + "/train_positions.f64", train_positions);
  nlohmann::json deltas = nlohmann::json::array();
  for (int l = 0; l < net.num_layers(); ++l) {
    const Eigen::VectorXd& d = net.node(l).delta();
    deltas.push_back(std::vector<double>(d.data(), d.data() + d.size()));
  }
  const double train_s = std::chrono::duration<double>(t1 - t0).count();
  const double exec_s = std::chrono::duration<double>(t2 - t1).count();
  const nlohmann::json timing = {{"train_views", train.views.size()}, {"test_views", test.views.size()},
                                 {"train_seconds", train_s}, {"execute_seconds", exec_s},
                                 {"train_cpu_seconds", c1 - c0}, {"execute_cpu_seconds", c2 - c1},
                                 {"execute_views_per_second", double(test.views.size()) / exec_s},
                                 {"peak_rss_mb", PeakRssMb()}, {"threads", HardwareThreads()},
                                 {"layer_deltas", deltas}, {"output_dim", net.output_dim()}};
  WriteFileAtomic(dir + "/slowmark_timing.json", timing.dump(2) + "\n");
  std::printf("%s\n", timing.dump(2).c_str());
  return 0;
}

}  // namespace
}  // namespace slowmark::sfa::bench

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--export=", 9) == 0) return slowmark::sfa::bench::Export(argv[i] + 9);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
