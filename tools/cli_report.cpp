// slowmark report: PNG plots and a readable report.md of a localization run
// (localize/report.h); with --zones-matrix, the zones' confusion matrix as a PNG
// (localize/zone_matrix_plot.h).
#include <cstdio>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/report.h"
#include "localize/zone_matrix_plot.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ReportArgs {
  std::string recording, out, scaling, zones_matrix;
  std::vector<std::string> estimates;
};

void RunReport(const ReportArgs& a) {
  if (a.estimates.empty() && a.zones_matrix.empty())
    throw UsageError("report: give --estimates (with --recording) or --zones-matrix");
  if (!a.zones_matrix.empty()) {
    const std::filesystem::path png = std::filesystem::path(a.out) / "zones_matrix.png";
    WriteImageAtomic(png, DrawZoneMatrix(a.zones_matrix));
    Wrote() << "wrote " << png.string() << "\n";
  }
  if (a.estimates.empty()) return;
  if (a.recording.empty()) throw UsageError("report --estimates needs --recording (the test recording with truth)");
  const Recording rec = ReadRecording(a.recording);
  ReportOptions o;
  o.scaling_json = a.scaling;
  for (const auto& f : WriteReport(rec, ReadEstimateFiles(a.estimates), a.out, o))
    Wrote() << "wrote " << f.string() << "\n";
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* r = app.add_subcommand("report", "Write PNG plots and a readable summary (report.md) of a localization run, or draw a zones confusion matrix");
  Input(r->add_option("--recording", a->recording, "Test recording with truth (with --estimates)"));
  Input(r->add_option("--estimates", a->estimates, "estimates.csv (repeat to merge runs)"));
  Input(r->add_option("--zones-matrix", a->zones_matrix,
                      "Confusion matrix CSV of `zones eval --matrix`: drawn as zones_matrix.png"));
  Output(r->add_option("--out", a->out, "Folder for the report"))->required();
  Input(r->add_option("--scaling", a->scaling, "scaling.json from the scaling experiment (optional)"));
  SetCallback(r, [a]() { RunReport(*a); });
}

}  // namespace slowmark::cli
