// slowmark localize: the robot's (x, y) in every frame of a recording, from a model folder of
// `slowmark map` (localize/localizer.h); writes estimates.csv (docs/formats.md).
#include <cstdio>
#include <memory>

#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/localizer.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct LocalizeArgs {
  std::string recording, model, out, prior;
  LocalizeOptions options;
};

void RunLocalize(LocalizeArgs a) {
  const Recording rec = ReadRecording(a.recording);
  a.options.prior = a.prior == "binary";
  const std::vector<Estimate> rows = Localize(rec, a.model, a.options);
  WriteEstimates(a.out, rows);
  Wrote() << "wrote " << a.out << ": " << rows.size() << " estimates for " << rec.frames.size() << " frames\n";
}

}  // namespace

void AddLocalizeCommand(CLI::App& app) {
  auto a = std::make_shared<LocalizeArgs>();
  CLI::App* l = app.add_subcommand("localize", "Estimate the robot's (x, y) in every frame of a recording with a model");
  Input(l->add_option("--recording", a->recording, "Test recording"))->required();
  Input(l->add_option("--model", a->model, "Model folder from `slowmark map`"))->required();
  Output(l->add_option("--out", a->out, "estimates.csv to write"))->required();
  LocalizeOptions& o = a->options;
  l->add_option("--prior", a->prior, "Use the model's coarse prior: binary (gates outliers, fills frames without landmarks)")
      ->check(CLI::IsMember({"binary"}));
  l->add_option("--gate", o.gate_radius, "With --prior: drop landmark estimates farther than this from the prior, m")
      ->capture_default_str();
  l->add_flag("!--prior-no-vote", o.prior_votes,
              "With --prior: only gate and fill; by default the prior also joins the fused average (weight 1 / its spread)");
  l->add_option("--max-support-ratio", o.support.max_distance_ratio,
                "A landmark estimate is low-confidence when its view lies farther from the mapping views, in slow-feature "
                "space, than this many times a typical held-out view")->capture_default_str();
  l->add_option("--max-appearance-ratio", o.support.max_appearance_ratio,
                "The same for the view's 12x12 thumbnail")->capture_default_str();
  l->add_option("--max-neighbour-spread", o.support.max_spread_m,
                "... or when its nearest mapping views come from places spread more than this, m")->capture_default_str();
  l->add_option("--agree", o.fusion.agree_m,
                "Fusion: a landmark within this distance of the consensus agrees with it, m")->capture_default_str();
  l->add_option("--max-expected-error", o.fusion.max_expected_error_m,
                "Fusion: low-confidence when the error the agreeing landmark estimates let one expect, 1 / the sum "
                "of 1 / each one's expected error (from how like the mapping views its view is), exceeds this, m: a "
                "weak estimate never decides alone")->capture_default_str();
  l->add_option("--min-agreement", o.fusion.min_agreement,
                "Fusion: below this share of agreeing weight the fused estimate is low-confidence")->capture_default_str();
  l->add_flag("!--no-geometry-check", o.geometry.enabled,
              "Do not flag fused rows whose position disagrees with where the landmarks appear (box height against "
              "the distance to each landmark's place, and the angle between two landmarks)");
  l->add_option("--max-size-log-ratio", o.geometry.max_size_log_ratio,
                "Geometry check: |log(box height x distance / the mapping views' median)| above this flags the row")
      ->capture_default_str();
  l->add_option("--max-bearing-error", o.geometry.max_bearing_error,
                "Geometry check: two landmarks' angle apart in the image against the one from the position, rad")
      ->capture_default_str();
  l->add_flag("--filter", o.filter,
              "Also write 'filtered' rows (with yaw and sigma columns): a particle filter over (x, y, yaw) that fuses "
              "the landmark (or Fourier-SFA) estimates, the wheel odometry and, when the model has one, the binary "
              "prior's codes, frame by frame (online: frame k uses frames <= k only)");
  l->add_flag("!--filter-no-binary", o.filter_binary, "With --filter: ignore the model's binary prior");
  TemporalFilterOptions& f = o.temporal;
  l->add_option("--filter-particles", f.particles, "With --filter: particles")->capture_default_str();
  l->add_option("--filter-seed", f.random_seed, "With --filter: random seed")->capture_default_str();
  l->add_option("--odom-alpha1", f.odometry.alpha1, "With --filter: rotation noise from rotation, rad^2/rad^2")
      ->capture_default_str();
  l->add_option("--odom-alpha2", f.odometry.alpha2, "With --filter: rotation noise from translation, rad^2/m^2")
      ->capture_default_str();
  l->add_option("--odom-alpha3", f.odometry.alpha3, "With --filter: translation noise from translation, m^2/m^2")
      ->capture_default_str();
  l->add_option("--odom-alpha4", f.odometry.alpha4, "With --filter: translation noise from rotation, m^2/rad^2")
      ->capture_default_str();
  l->add_option("--outlier-share", f.likelihood.outlier_share,
                "With --filter: share of landmark estimates taken for outliers (the uniform floor), 0..1")
      ->capture_default_str();
  l->add_option("--sigma-scale", f.likelihood.sigma_scale,
                "With --filter: a landmark estimate's sigma is its expected error (or validation median) / 1.177 times this")
      ->capture_default_str();
  l->add_option("--filter-low-confidence-sigma-scale", f.likelihood.low_confidence_sigma_scale,
                "With --filter: a low-confidence landmark estimate's sigma is this many times larger, >= 1")
      ->capture_default_str();
  l->add_flag("!--filter-no-expected-error", f.likelihood.sigma_from_expected_error,
              "With --filter: take each landmark estimate's sigma from its landmark's validation median, not from "
              "its own expected error");
  l->add_option("--filter-reset-frames", f.reset_min_frames,
                "With --filter: frames in a row in which the supported landmark estimates agree with each other and "
                "not with the filter before particles are injected there (a kidnap)")
      ->capture_default_str();
  SetCallback(l, [a]() { RunLocalize(*a); });
}

}  // namespace slowmark::cli
