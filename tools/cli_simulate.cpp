// Verbs: simulate (render a garden recording), preview (contact sheet + map of a recording).
#include <cstdio>
#include <memory>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/recording.h"
#include "tools/cli_common.h"
#include "tools/simgarden/preview.h"
#include "tools/simgarden/simulate.h"

namespace slowmark::cli {
namespace {

struct SimulateArgs {
  sim::SimulateOptions options;
  std::string anchors = "on";
  std::string image_format = "jpg";
  std::string out;
  std::string zone_grid;  // "CxR", empty: the scene's zones
};

void AddSimulateOptions(CLI::App* cmd, SimulateArgs* a) {
  sim::SimulateOptions& o = a->options;
  cmd->add_option("--scene", o.scene, "Garden: small (~88 m2), sim18 (18x18 m), big (~494 m2)")
      ->check(CLI::IsMember({"small", "sim18", "big"}))->capture_default_str();
  cmd->add_option("--trajectory", o.trajectory, "random | border | infield | grid | stripes")
      ->check(CLI::IsMember({"random", "border", "infield", "grid", "stripes"}))->capture_default_str();
  cmd->add_option("--frames", o.frames, "Number of frames (0: 1500, or every grid position)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--anchors", a->anchors, "AprilTag boards present (on) or removed (off)")
      ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
  cmd->add_option("--condition", o.condition, "sunny | overcast | evening | dusk")
      ->check(CLI::IsMember({"sunny", "overcast", "evening", "dusk"}))->capture_default_str();
  cmd->add_flag("--dynamic", o.dynamic, "People walking, furniture moved");
  cmd->add_option("--seed", o.random_seed, "Random seed (trajectory, noise, dynamic objects)")->capture_default_str();
  cmd->add_option("--width", o.width, "Panorama width, px (360 deg)")->capture_default_str();
  cmd->add_option("--height", o.height, "Panorama height, px (square pixels)")->capture_default_str();
  cmd->add_option("--samples", o.samples, "Supersampling per pixel side, 1..4")->capture_default_str();
  cmd->add_flag("--pinhole", o.pinhole, "Also render forward pinhole views into <out>/pinhole/");
  cmd->add_option("--frame-rate", o.frame_rate, "Frames per second, Hz")->capture_default_str();
  cmd->add_option("--image-format", a->image_format, "jpg or png")
      ->check(CLI::IsMember({"jpg", "png"}))->capture_default_str();
  cmd->add_option("--zone-grid", a->zone_grid,
                  "Name the zones as a grid of C x R cells over the lawn (e.g. 5x4: c1r1 .. c5r4) instead of the "
                  "scene's zones, for the zone-scaling experiment");
  cmd->add_flag("--force", o.overwrite, "Replace the output folder if it exists");
}

// "5x4" -> 5 columns, 4 rows; UsageError otherwise.
void ParseZoneGrid(const std::string& text, sim::SimulateOptions* o) {
  if (text.empty()) return;
  const size_t x = text.find('x');
  int cols = 0, rows = 0;
  size_t used_c = 0, used_r = 0;
  try {
    if (x != std::string::npos) {
      cols = std::stoi(text.substr(0, x), &used_c);
      rows = std::stoi(text.substr(x + 1), &used_r);
    }
  } catch (const std::exception&) {
    cols = rows = 0;
  }
  if (x == std::string::npos || used_c != x || used_r != text.size() - x - 1 || cols < 1 || rows < 1 || cols > 100 ||
      rows > 100)
    throw UsageError("simulate --zone-grid: expected CxR with C and R in 1..100, e.g. 5x4 (got '" + text + "')");
  o->zone_grid_cols = cols;
  o->zone_grid_rows = rows;
}

void Finalize(SimulateArgs* a) {
  ParseZoneGrid(a->zone_grid, &a->options);
  a->options.anchors = a->anchors == "on";
  a->options.image_extension = "." + a->image_format;
}

void PrintReport(const sim::SimulateReport& r, const std::string& out) {
  Wrote() << "wrote " << out << ": " << r.frames << " frames, path " << FormatFixed(r.path_length, 1) << " m, "
          << FormatFixed(r.seconds, 1) << " s (" << FormatFixed(r.frames / std::max(1e-9, r.seconds), 2)
          << " frames/s)\n";
  for (size_t i = 0; i < r.tag_visible_frames.size(); ++i)
    Wrote() << "  tag " << i << " visible in " << r.tag_visible_frames[i] << " frames\n";
  for (size_t i = 0; i < r.landmark_visible_frames.size(); ++i)
    Wrote() << "  landmark " << i << " visible in " << r.landmark_visible_frames[i] << " frames\n";
}
}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Render a recording of a robot in a simulated garden");
  AddSimulateOptions(cmd, args.get());
  Output(cmd->add_option("--out", args->out, "Output recording folder"))->required();
  SetCallback(cmd, [args]() {
    Finalize(args.get());
    PrintReport(sim::Simulate(args->options, args->out), args->out);
  });

  auto preview_rec = std::make_shared<std::string>();
  auto preview_out = std::make_shared<std::string>();
  CLI::App* prev = app.add_subcommand("preview", "Write a contact sheet and a top-down map of a simulated recording");
  Input(prev->add_option("--recording", *preview_rec, "Recording folder"))->required();
  Output(prev->add_option("--out", *preview_out, "Folder for contact_sheet.png and map.png"))->required();
  SetCallback(prev, [preview_rec, preview_out]() {
    const Recording rec = ReadRecording(*preview_rec);
    for (const auto& p : sim::WritePreview(rec, *preview_out, {})) Wrote() << "wrote " << p.string() << "\n";
  });

}

}  // namespace slowmark::cli
