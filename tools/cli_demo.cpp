// `slowmark demo`: the README's main job, the whole pipeline on a small simulated garden.
#include <cstdio>
#include <memory>

#include "tools/cli_common.h"
#include "tools/demo_pipeline.h"

namespace slowmark::cli {

void AddDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  auto out = std::make_shared<std::string>("demo");
  CLI::App* d = app.add_subcommand(
      "demo",
      "The main job: simulate a garden (a mapping run with AprilTag anchors, a test run without), then anchors, "
      "define, label, train the detector, map, localize, evaluate and report. Prints the results table.");
  Output(d->add_option("--out", *out, "Output folder (replaced)"))->capture_default_str();
  d->add_option("--scene", o->scene, "small | sim18 | big")->check(CLI::IsMember({"small", "sim18", "big"}))->capture_default_str();
  d->add_option("--frames", o->mapping_frames, "Frames of the mapping run (random traversal, 5 Hz)")->capture_default_str();
  d->add_option("--test-trajectory", o->test_trajectory, "Trajectory of the test run")
      ->check(CLI::IsMember({"random", "border", "infield", "grid", "stripes"}))->capture_default_str();
  d->add_option("--test-frames", o->test_frames, "Frames of the test run (0: every grid position)")->capture_default_str();
  d->add_option("--condition", o->condition, "sunny | overcast | evening | dusk")
      ->check(CLI::IsMember({"sunny", "overcast", "evening", "dusk"}))->capture_default_str();
  d->add_option("--seed", o->random_seed, "Random seed")->capture_default_str();
  d->add_option("--samples", o->samples, "Simulator supersampling per pixel side")->capture_default_str();
  d->add_option("--width", o->width, "Panorama width, px (height = width / 6; smaller is faster, tags decode less far)")
      ->capture_default_str();
  d->add_flag("!--no-prior", o->binary_prior, "Skip the binary-code prior (GIST codes + particle filter)");
  d->add_flag("!--no-filter", o->filter, "Skip the temporal filter (the 'filtered' estimator)");
  SetCallback(d, [o, out]() {
    const DemoResult r = RunDemo(*o, *out);
    std::printf("\nLandmarks alone:\n%s\n", r.table.c_str());
    if (const EstimatorMetrics* f = r.metrics.Find("filtered"))
      std::printf("Temporal filter (landmarks + odometry, and binary codes where the model has a prior): median %.2f m, mean %.2f m, p90 %.2f m "
                  "[%.0f %% of the frames]\n\n", f->median, f->mean, f->p90, 100 * f->detection_rate);
    if (o->binary_prior) std::printf("With the binary-code prior:\n%s\n", r.table_prior.c_str());
    double total = 0;
    for (const auto& [name, s] : r.stage_seconds) total += s;
    std::printf("total %.0f s; report: %s\nsummary: %s/summary.md\n", total, r.report.c_str(), out->c_str());
  });
}

}  // namespace slowmark::cli
