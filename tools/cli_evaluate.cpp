// slowmark evaluate: estimates against the recording's truth (localize/evaluation.h): median,
// mean and p90 error and the detection rate per estimator, into metrics.json and a markdown
// table beside it; optionally the scaling experiment of ICIAP 2022 §4.3 (localize/scaling.h).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/atomic_file.h"
#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/evaluation.h"
#include "localize/scaling.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct EvaluateArgs {
  std::string recording, out, scaling_out;
  std::vector<std::string> estimates;
  ScalingOptions scaling;
};

void RunEvaluate(const EvaluateArgs& a) {
  const Recording rec = ReadRecording(a.recording);
  const std::vector<Estimate> rows = ReadEstimateFiles(a.estimates);
  if (!a.scaling_out.empty()) {  // first, so that bad options fail before anything is written
    const ScalingCurve curve = ComputeScaling(rec, rows, a.scaling, a.estimates.front());
    WriteFileAtomic(a.scaling_out, ScalingJson(curve, a.scaling).dump(2) + "\n");
    std::printf("%s\nwrote %s\n", ScalingMarkdown(curve).c_str(), a.scaling_out.c_str());
  }
  const Metrics metrics = Evaluate(rec, rows, a.estimates.front());
  const std::string md = MetricsMarkdown(metrics);
  WriteFileAtomic(a.out, MetricsJson(metrics).dump(2) + "\n");
  std::filesystem::path md_path = a.out;
  md_path.replace_extension(".md");
  WriteFileAtomic(md_path, md);
  std::printf("%s\nwrote %s and %s\n", md.c_str(), a.out.c_str(), md_path.c_str());
}

}  // namespace

void AddEvaluateCommand(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* e = app.add_subcommand("evaluate", "Compare estimates with the recording's truth: median, mean, p90 error, detection rate");
  Input(e->add_option("--recording", a->recording, "Test recording with truth"))->required();
  Input(e->add_option("--estimates", a->estimates, "estimates.csv (repeat to merge runs, e.g. landmark-sfa and fourier-sfa)"))->required();
  Output(e->add_option("--out", a->out, "metrics.json to write (a markdown table goes next to it, .md)"), {".md"})->required();
  Output(e->add_option("--scaling", a->scaling_out,
                       "Also run the scaling experiment (ICIAP 4.3): write scaling.json here (median error against the "
                       "number of landmarks, over random orders of the landmarks in the estimates)"));
  e->add_option("--permutations", a->scaling.permutations, "With --scaling: random landmark orders")->capture_default_str();
  e->add_option("--seed", a->scaling.seed, "With --scaling: seed of the orders")->capture_default_str();
  SetCallback(e, [a]() { RunEvaluate(*a); });
}

}  // namespace slowmark::cli
