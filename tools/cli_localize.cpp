// Verbs: map (train per-landmark or Fourier-SFA estimators), localize (estimates.csv),
// evaluate (metrics.json + markdown table), report (plots + report.md).
#include <cstdio>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/recording.h"
#include "localize/evaluation.h"
#include "localize/localizer.h"
#include "localize/pipeline.h"
#include "localize/report.h"
#include "localize/scaling.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

// Reads one or more estimates.csv files into one list (e.g. landmark-sfa and fourier-sfa runs).
std::vector<Estimate> ReadAll(const std::vector<std::string>& files) {
  std::vector<Estimate> all;
  for (const std::string& f : files) {
    const std::vector<Estimate> rows = ReadEstimates(f);
    all.insert(all.end(), rows.begin(), rows.end());
  }
  return all;
}

struct MapArgs {
  std::string recording, out, landmarks, detector;
  MapOptions options;
};

void PrintManifest(const MapReport& r, const std::string& out) { std::fputs(r.BriefReport(out).c_str(), stdout); }
}  // namespace

void AddLocalizeCommand(CLI::App& app) {
  auto map = std::make_shared<MapArgs>();
  CLI::App* m = app.add_subcommand("map", "Train position estimators on a mapping recording and write a model folder");
  Input(m->add_option("--recording", map->recording, "Mapping recording (needs truth poses)"))->required();
  Output(m->add_option("--out", map->out, "Model folder to write"))->required();
  m->add_option("--method", map->options.method, "landmark-sfa (per-landmark SFA) or fourier-sfa (whole-panorama baseline)")
      ->check(CLI::IsMember({"landmark-sfa", "fourier-sfa"}))->capture_default_str();
  Input(m->add_option("--landmarks", map->landmarks, "landmarks.json (landmark-sfa)"));
  Input(m->add_option("--detector", map->detector, "Landmark detector folder (landmark-sfa)"));
  m->add_flag("--force", map->options.overwrite, "Replace the model folder if it exists");
  m->add_flag("--drop-undetected", map->options.drop_undetected,
              "Skip, with a warning, landmarks detected in too few mapping frames instead of failing");
  m->add_flag("--light-robust", map->options.landmark.light_robust,
              "Choose each landmark's network also by its error on relit held-out views (tests under other light; "
              "costs accuracy under the mapping run's light)");
  m->add_flag("--keep-weak", map->options.keep_weak,
              "Keep landmarks whose validation median is above --max-weak-ratio of the constant guess's (by default "
              "they are dropped: they cannot help the fusion)");
  m->add_option("--max-weak-ratio", map->options.max_weak_ratio,
                "A landmark is weak when its validation median exceeds this share of always answering the mean position")
      ->capture_default_str();
  auto coverage_only = std::make_shared<bool>(false);
  m->add_flag("--coverage-only", *coverage_only,
              "Only measure where the mapping run holds (share of the lawn within --coverage-radius of its path, the "
              "areas left out) and write coverage.json and coverage.png into --out; takes seconds");
  m->add_option("--coverage-radius", map->options.coverage.radius_m,
                "Coverage: a mapping position covers the lawn within this distance, m")->capture_default_str();
  m->add_option("--min-coverage", map->options.coverage.min_share,
                "Coverage: warn, naming the areas to drive through, below this share of the lawn")->capture_default_str();
  m->add_flag("!--no-light-jitter", map->options.landmark.light_jitter,
              "Train each landmark's network on its views alone (by default every view is followed by a copy under "
              "another light, a smooth gain field and a gamma change, so that its slow features ignore the light)");
  m->add_flag("--occluder-jitter", map->options.landmark.occluder_jitter,
              "Also put an occluder (a band of flat colour) into half of the light-jittered copies");
  auto map_prior = std::make_shared<std::string>();
  m->add_option("--prior", *map_prior, "Also build a coarse prior: binary (GIST codes + particle filter, landmark-sfa)")
      ->check(CLI::IsMember({"binary"}));
  SetCallback(m, [map, map_prior, coverage_only]() {
    map->options.binary_prior = *map_prior == "binary";
    const Recording rec = ReadRecording(map->recording);
    if (*coverage_only) {
      MapCoverageOnly(rec, map->options, map->out);  // prints the coverage on stderr
      std::printf("wrote %s/coverage.json and coverage.png\n", map->out.c_str());
      return;
    }
    if (map->options.method == "fourier-sfa") {
      if (map->options.binary_prior)
        throw UsageError("map: --prior binary is built beside the landmarks' estimators: use it with --method "
                         "landmark-sfa (a fourier-sfa model has no prior)");
      PrintManifest(MapFourierSfa(rec, map->options, map->out), map->out);
      return;
    }
    if (map->landmarks.empty() || map->detector.empty())
      throw UsageError("map --method landmark-sfa needs --landmarks landmarks.json and --detector DETECTOR");
    PrintManifest(MapLandmarkSfa(rec, map->landmarks, map->detector, map->options, map->out), map->out);
  });

  auto loc = std::make_shared<std::array<std::string, 3>>();
  CLI::App* l = app.add_subcommand("localize", "Estimate the robot's (x, y) in every frame of a recording with a model");
  Input(l->add_option("--recording", (*loc)[0], "Test recording"))->required();
  Input(l->add_option("--model", (*loc)[1], "Model folder from `slowmark map`"))->required();
  Output(l->add_option("--out", (*loc)[2], "estimates.csv to write"))->required();
  auto loc_prior = std::make_shared<std::string>();
  auto loc_options = std::make_shared<LocalizeOptions>();
  l->add_option("--prior", *loc_prior, "Use the model's coarse prior: binary (gates outliers, fills frames without landmarks)")
      ->check(CLI::IsMember({"binary"}));
  l->add_option("--gate", loc_options->gate_radius, "With --prior: drop landmark estimates farther than this from the prior, m")
      ->capture_default_str();
  l->add_flag("!--prior-no-vote", loc_options->prior_votes,
              "With --prior: only gate and fill; by default the prior also joins the fused average (weight 1 / its spread)");
  l->add_option("--max-support-ratio", loc_options->support.max_distance_ratio,
                "A landmark estimate is low-confidence when its view lies farther from the mapping views, in slow-feature "
                "space, than this many times a typical held-out view")->capture_default_str();
  l->add_option("--max-appearance-ratio", loc_options->support.max_appearance_ratio,
                "The same for the view's 12x12 thumbnail")->capture_default_str();
  l->add_option("--max-neighbour-spread", loc_options->support.max_spread_m,
                "... or when its nearest mapping views come from places spread more than this, m")->capture_default_str();
  l->add_option("--agree", loc_options->fusion.agree_m,
                "Fusion: a landmark within this distance of the consensus agrees with it, m")->capture_default_str();
  l->add_option("--max-expected-error", loc_options->fusion.max_expected_error_m,
                "Fusion: low-confidence when 1 / the agreeing landmarks' summed weight (1 / validation error) exceeds "
                "this, m: a weak landmark never decides alone")->capture_default_str();
  l->add_option("--min-agreement", loc_options->fusion.min_agreement,
                "Fusion: below this share of agreeing weight the fused estimate is low-confidence")->capture_default_str();
  SetCallback(l, [loc, loc_prior, loc_options]() {
    const Recording rec = ReadRecording((*loc)[0]);
    loc_options->prior = *loc_prior == "binary";
    const std::vector<Estimate> rows = Localize(rec, (*loc)[1], *loc_options);
    WriteEstimates((*loc)[2], rows);
    std::printf("wrote %s: %zu estimates for %zu frames\n", (*loc)[2].c_str(), rows.size(), rec.frames.size());
  });

  auto ev = std::make_shared<std::array<std::string, 3>>();
  auto ev_files = std::make_shared<std::vector<std::string>>();
  CLI::App* e = app.add_subcommand("evaluate", "Compare estimates with the recording's truth: median, mean, p90 error, detection rate");
  Input(e->add_option("--recording", (*ev)[0], "Test recording with truth"))->required();
  Input(e->add_option("--estimates", *ev_files, "estimates.csv (repeat to merge runs, e.g. landmark-sfa and fourier-sfa)"))->required();
  Output(e->add_option("--out", (*ev)[2], "metrics.json to write (a markdown table goes next to it, .md)"), {".md"})->required();
  auto scaling = std::make_shared<ScalingOptions>();
  Output(e->add_option("--scaling", (*ev)[1],
                "Also run the scaling experiment (ICIAP 4.3): write scaling.json here (median error against the "
                "number of landmarks, over random orders of the landmarks in the estimates)"));
  e->add_option("--permutations", scaling->permutations, "With --scaling: random landmark orders")->capture_default_str();
  e->add_option("--seed", scaling->seed, "With --scaling: seed of the orders")->capture_default_str();
  SetCallback(e, [ev, ev_files, scaling]() {
    const Recording rec = ReadRecording((*ev)[0]);
    const std::vector<Estimate> rows = ReadAll(*ev_files);
    if (!(*ev)[1].empty()) {  // first, so that bad options fail before anything is written
      const ScalingCurve curve = ComputeScaling(rec, rows, *scaling, ev_files->front());
      WriteFileAtomic((*ev)[1], ScalingJson(curve, *scaling).dump(2) + "\n");
      std::printf("%s\nwrote %s\n", ScalingMarkdown(curve).c_str(), (*ev)[1].c_str());
    }
    const Metrics metrics = Evaluate(rec, rows, ev_files->front());
    const std::string md = MetricsMarkdown(metrics);
    WriteFileAtomic((*ev)[2], MetricsJson(metrics).dump(2) + "\n");
    std::filesystem::path md_path = (*ev)[2];
    md_path.replace_extension(".md");
    WriteFileAtomic(md_path, md);
    std::printf("%s\nwrote %s and %s\n", md.c_str(), (*ev)[2].c_str(), md_path.c_str());
  });

  auto rep = std::make_shared<std::array<std::string, 4>>();
  auto rep_files = std::make_shared<std::vector<std::string>>();
  CLI::App* r = app.add_subcommand("report", "Write PNG plots and a readable summary (report.md) of a localization run");
  Input(r->add_option("--recording", (*rep)[0], "Test recording with truth"))->required();
  Input(r->add_option("--estimates", *rep_files, "estimates.csv (repeat to merge runs)"))->required();
  Output(r->add_option("--out", (*rep)[2], "Folder for the report"))->required();
  Input(r->add_option("--scaling", (*rep)[3], "scaling.json from the scaling experiment (optional)"));
  SetCallback(r, [rep, rep_files]() {
    const Recording rec = ReadRecording((*rep)[0]);
    ReportOptions o;
    o.scaling_json = (*rep)[3];
    for (const auto& f : WriteReport(rec, ReadAll(*rep_files), (*rep)[2], o)) std::printf("wrote %s\n", f.c_str());
  });
}

}  // namespace slowmark::cli
