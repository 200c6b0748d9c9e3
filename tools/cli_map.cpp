// slowmark map: trains the position estimators on a mapping recording and writes a model
// folder (localize/pipeline.h): per-landmark SFA (ICIAP 2022 §3.3-§3.4) or the whole-panorama
// Fourier-SFA baseline, optionally with the binary-code prior (ICRA 2010).
#include <cstdio>
#include <memory>

#include "core/error.h"
#include "core/recording.h"
#include "localize/pipeline.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct MapArgs {
  std::string recording, out, landmarks, detector, prior;
  std::vector<std::string> view_normalizations;  // names; empty: the defaults
  bool coverage_only = false;
  MapOptions options;
};

void RunMap(MapArgs a) {
  a.options.binary_prior = a.prior == "binary";
  if (!a.view_normalizations.empty()) {
    a.options.landmark.view_normalizations.clear();
    for (const std::string& n : a.view_normalizations)
      a.options.landmark.view_normalizations.push_back(ParseViewNormalization(n, "map: --view-normalization"));
  }
  const Recording rec = ReadRecording(a.recording);
  if (a.coverage_only) {
    MapCoverageOnly(rec, a.options, a.out);  // prints the coverage on stderr
    Wrote() << "wrote " << a.out << "/coverage.json and coverage.png\n";
    return;
  }
  if (a.options.method == "fourier-sfa") {
    if (a.options.binary_prior)
      throw UsageError("map: --prior binary is built beside the landmarks' estimators: use it with --method "
                       "landmark-sfa (a fourier-sfa model has no prior)");
    std::fputs(MapFourierSfa(rec, a.options, a.out).BriefReport(a.out).c_str(), stdout);
    return;
  }
  if (a.landmarks.empty() || a.detector.empty())
    throw UsageError("map --method landmark-sfa needs --landmarks landmarks.json and --detector DETECTOR");
  std::fputs(MapLandmarkSfa(rec, a.landmarks, a.detector, a.options, a.out).BriefReport(a.out).c_str(), stdout);
}

}  // namespace

void AddMapCommand(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* m = app.add_subcommand("map", "Train position estimators on a mapping recording and write a model folder");
  Input(m->add_option("--recording", a->recording, "Mapping recording (needs truth poses)"))->required();
  Output(m->add_option("--out", a->out, "Model folder to write"))->required();
  m->add_option("--method", a->options.method, "landmark-sfa (per-landmark SFA) or fourier-sfa (whole-panorama baseline)")
      ->check(CLI::IsMember({"landmark-sfa", "fourier-sfa"}))->capture_default_str();
  Input(m->add_option("--landmarks", a->landmarks, "landmarks.json (landmark-sfa)"));
  Input(m->add_option("--detector", a->detector, "Landmark detector folder (landmark-sfa)"));
  m->add_flag("--force", a->options.overwrite, "Replace the model folder if it exists");
  m->add_flag("--drop-undetected", a->options.drop_undetected,
              "Skip, with a warning, landmarks detected in too few mapping frames instead of failing");
  m->add_flag("--light-robust", a->options.landmark.light_robust,
              "Choose each landmark's network also by its error on relit held-out views (for tests under other "
              "light)");
  m->add_flag("--keep-weak", a->options.keep_weak,
              "Keep landmarks whose validation median is above --max-weak-ratio of the constant guess's (by default "
              "they are dropped: they cannot help the fusion)");
  m->add_option("--max-weak-ratio", a->options.max_weak_ratio,
                "A landmark is weak when its validation median exceeds this share of always answering the mean position")
      ->capture_default_str();
  m->add_flag("--coverage-only", a->coverage_only,
              "Only measure where the mapping run holds (share of the lawn within --coverage-radius of its path, the "
              "areas left out) and write coverage.json and coverage.png into --out; takes seconds");
  m->add_option("--coverage-radius", a->options.coverage.radius_m,
                "Coverage: a mapping position covers the lawn within this distance, m")->capture_default_str();
  m->add_option("--min-coverage", a->options.coverage.min_share,
                "Coverage: warn, naming the areas to drive through, below this share of the lawn")->capture_default_str();
  m->add_flag("!--no-light-jitter", a->options.landmark.light_jitter,
              "Train each landmark's network on its views alone (by default every view is followed by a copy under "
              "another light, a smooth gain field and a gamma change, so that its slow features ignore the light)");
  m->add_flag("--occluder-jitter", a->options.landmark.occluder_jitter,
              "Also put an occluder (a band of flat colour) into half of the light-jittered copies");
  m->add_option("--crop-jitter", a->options.landmark.crop_jitter,
                "Also cut each jittered copy as from another box: shifted by up to this share of its side, scaled by "
                "up to exp(+-this) in each direction (the detector's boxes are not exact); 0: off")
      ->capture_default_str();
  m->add_option("--view-normalization", a->view_normalizations,
                "How each landmark's views are normalized before its network: none, global (the view's brightness "
                "and contrast), local (the contrast around each pixel, --local-contrast-sigma); several: one network "
                "each, the lowest held-out median is kept (default: none global)")
      ->delimiter(',')
      ->check(CLI::IsMember({"none", "global", "local"}));
  m->add_option("--local-contrast-sigma", a->options.landmark.local_contrast_sigma,
                "The Gaussian of the local view normalization, px on the 120 px view")->capture_default_str();
  m->add_option("--prior", a->prior, "Also build a coarse prior: binary (GIST codes + particle filter, landmark-sfa)")
      ->check(CLI::IsMember({"binary"}));
  SetCallback(m, [a]() { RunMap(*a); });
}

}  // namespace slowmark::cli
