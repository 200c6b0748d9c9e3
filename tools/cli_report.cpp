// slowmark report: PNG plots and a readable report.md of a localization run
// (localize/report.h).
#include <cstdio>
#include <memory>

#include "core/recording.h"
#include "localize/estimates.h"
#include "localize/report.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ReportArgs {
  std::string recording, out, scaling;
  std::vector<std::string> estimates;
};

void RunReport(const ReportArgs& a) {
  const Recording rec = ReadRecording(a.recording);
  ReportOptions o;
  o.scaling_json = a.scaling;
  for (const auto& f : WriteReport(rec, ReadEstimateFiles(a.estimates), a.out, o))
    Wrote() << "wrote " << f.string() << "\n";
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* r = app.add_subcommand("report", "Write PNG plots and a readable summary (report.md) of a localization run");
  Input(r->add_option("--recording", a->recording, "Test recording with truth"))->required();
  Input(r->add_option("--estimates", a->estimates, "estimates.csv (repeat to merge runs)"))->required();
  Output(r->add_option("--out", a->out, "Folder for the report"))->required();
  Input(r->add_option("--scaling", a->scaling, "scaling.json from the scaling experiment (optional)"));
  SetCallback(r, [a]() { RunReport(*a); });
}

}  // namespace slowmark::cli
