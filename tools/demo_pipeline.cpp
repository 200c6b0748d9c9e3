#include "tools/demo_pipeline.h"

#include <chrono>
#include <cstdio>
#include <map>

#include "anchors/anchor_track.h"
#include "anchors/anchors_csv.h"
#include "anchors/apriltag_detector.h"
#include "core/limits.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/truth.h"
#include "landmarks/define.h"
#include "landmarks/detector.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"
#include "landmarks/odometry_fill.h"
#include "localize/localizer.h"
#include "localize/pipeline.h"
#include "localize/report.h"
#include "tools/simgarden/preview.h"
#include "tools/simgarden/simulate.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

class StageTimer {
 public:
  explicit StageTimer(DemoResult* r) : result_(r) {}
  template <typename F>
  auto Run(const std::string& name, F&& f) {
    if (!DefaultProgressOptions().quiet) std::fprintf(stderr, "== %s\n", name.c_str());
    const auto start = std::chrono::steady_clock::now();
    auto done = [&]() {
      result_->stage_seconds.push_back({name, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
    };
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      done();
    } else {
      auto value = f();
      done();
      return value;
    }
  }

 private:
  DemoResult* result_;
};

Recording Simulate(const DemoOptions& o, const std::string& trajectory, int frames, bool anchors, uint64_t seed,
                   const fs::path& dir) {
  sim::SimulateOptions so;
  so.scene = o.scene;
  so.trajectory = trajectory;
  so.frames = frames;
  so.anchors = anchors;
  so.condition = o.condition;
  so.random_seed = seed;
  so.samples = o.samples;
  so.width = o.width;
  so.height = o.width / 6;
  so.overwrite = true;
  sim::Simulate(so, dir);
  return ReadRecording(dir);
}

// The user's one drawn box per landmark: the truth box of landmark i in the frame where tag i
// is detected with the largest box while the landmark is visible.
std::vector<LandmarkSpec> DefineLandmarks(const Recording& rec, const std::vector<AnchorRow>& anchors) {
  std::map<std::pair<long, int>, double> detected;  // (frame, tag) -> box width
  for (const AnchorRow& a : anchors)
    if (a.source == AnchorSource::kDetector) detected[{a.frame, a.id}] = a.box.w;
  std::map<int, std::pair<double, TruthRow>> best;
  for (const TruthRow& t : ReadTruth(rec.dir / "truth.csv")) {
    if (t.kind != "landmark" || !t.visible) continue;
    const auto d = detected.find({t.frame, t.id});
    if (d == detected.end()) continue;
    if (!best.count(t.id) || d->second > best[t.id].first) best[t.id] = {d->second, t};
  }
  std::vector<LandmarkSpec> specs;
  for (const auto& [id, choice] : best) {
    DefineContext c;
    c.recording = &rec;
    c.anchors = &anchors;
    c.anchor = id;
    c.id = id;
    specs.push_back(DefineFromBox(c, choice.second.frame, choice.second.box));
  }
  if (specs.empty()) throw Error(rec.dir.string() + ": no landmark was visible next to a detected tag");
  return specs;
}
}  // namespace

void DemoOptions::Check() const {
  CheckOption(mapping_frames >= 200 && mapping_frames <= kMaxFrames, "DemoOptions", "mapping_frames",
              "must be 200..1000000", mapping_frames);
  CheckOption(test_frames >= 0 && test_frames <= kMaxFrames, "DemoOptions", "test_frames",
              "must be 0..1000000", test_frames);
  CheckOption(samples >= 1 && samples <= 4, "DemoOptions", "samples", "must be 1..4", samples);
  CheckOption(width >= 360 && width % 6 == 0, "DemoOptions", "width", "must be >= 360 and a multiple of 6", width);
}

namespace {

// Anchors, landmarks, labels and the detector (the boards hidden), into `out`.
void LearnLandmarks(const Recording& mapping, const fs::path& out, StageTimer& t) {
  const std::vector<AnchorRow> anchors = t.Run("anchors", [&] {
    AnchorTrackOptions ao;
    const AprilTagOptions tag;
    auto rows = TrackAnchors(mapping, [tag]() { return std::make_unique<AprilTagDetector>(tag); }, ao);
    WriteAnchors(out / "anchors.csv", rows);
    return rows;
  });
  const std::vector<LandmarkSpec> specs = t.Run("define landmarks", [&] {
    auto s = DefineLandmarks(mapping, anchors);
    WriteLandmarks(out / "landmarks.json", s);
    return s;
  });
  t.Run("label", [&] {
    std::vector<LabelRow> labels = GenerateLabels(mapping, anchors, specs);
    if (mapping.has_odometry) {  // as `landmarks label` does by default
      OdometryFillOptions fo;
      labels = FillLabelsByOdometry(mapping, labels, fo);
    }
    WriteLabels(out / "labels.csv", labels);
  });
  t.Run("train landmark detector", [&] {
    DetectorOptions d;
    TrainDetector(mapping, ReadLabels(out / "labels.csv"), specs, d, nullptr, anchors).Save(out / "detector");
  });
}

// The landmark model localized with the binary prior: estimates_prior.csv, report_prior/ and
// the figures in *result.
void LocalizeWithPrior(const Recording& test, const fs::path& out, StageTimer& t, DemoResult* result) {
  LocalizeOptions lo;
  lo.prior = true;
  const auto with_prior = t.Run("localize (landmark-SFA + prior)", [&] { return Localize(test, out / "model", lo); });
  WriteEstimates(out / "estimates_prior.csv", with_prior);
  result->metrics_prior = Evaluate(test, with_prior);
  result->table_prior = MetricsMarkdown(result->metrics_prior);
  WriteReport(test, with_prior, out / "report_prior");
}

std::string SummaryMarkdown(const DemoOptions& o, const Recording& mapping, const Recording& test, const DemoResult& r) {
  std::string md = "# slowmark demo\n\nScene `" + o.scene + "`, condition `" + o.condition + "`, seed " +
                   std::to_string(o.random_seed) + ": a " + std::to_string(mapping.frames.size()) +
                   "-frame mapping run with anchors, a " + std::to_string(test.frames.size()) + "-frame `" +
                   o.test_trajectory + "` test run without them.\n\n" + r.table + "\n";
  if (o.binary_prior)
    md += "With the binary-code prior (gate " + FormatFixed(LocalizeOptions().gate_radius, 1) +
          " m, the prior averaged in with weight 1 / its spread; report: [report_prior/report.md](report_prior/report.md)):\n\n" + r.table_prior + "\n";
  md += "| stage | seconds |\n|---|---|\n";
  for (const auto& [name, s] : r.stage_seconds) md += "| " + name + " | " + FormatFixed(s, 1) + " |\n";
  md += "\nReport: [report/report.md](report/report.md). Preview: [preview/contact_sheet.png](preview/contact_sheet.png), "
        "[preview/map.png](preview/map.png).\n";
  return md;
}

}  // namespace

DemoResult RunDemo(const DemoOptions& o, const fs::path& final_out) {
  o.Check();
  DemoResult result;
  StageTimer t(&result);
  AtomicDirectory folder(final_out, true);  // built aside: a failed demo leaves the old one
  const fs::path out = folder.path();
  const Recording mapping = t.Run("simulate mapping recording (anchors on)", [&] {
    return Simulate(o, "random", o.mapping_frames, true, o.random_seed, out / "mapping");
  });
  const Recording test = t.Run("simulate test recording (anchors off)", [&] {
    return Simulate(o, o.test_trajectory, o.test_frames, false, o.random_seed + 1000, out / "test");
  });
  t.Run("preview", [&] { sim::WritePreview(mapping, out / "preview", {}); });
  LearnLandmarks(mapping, out, t);
  MapOptions mo;
  mo.overwrite = true;
  mo.binary_prior = o.binary_prior;
  t.Run(o.binary_prior ? "map (landmark-SFA + binary prior)" : "map (landmark-SFA)",
        [&] { MapLandmarkSfa(mapping, out / "landmarks.json", out / "detector", mo, out / "model"); });
  LocalizeOptions landmark_lo;
  landmark_lo.filter = o.filter;
  std::vector<Estimate> estimates = t.Run(o.filter ? "localize (landmark-SFA + temporal filter)" : "localize (landmark-SFA)",
                                          [&] { return Localize(test, out / "model", landmark_lo); });
  WriteEstimates(out / "estimates.csv", estimates);
  if (o.binary_prior) LocalizeWithPrior(test, out, t, &result);
  if (o.fourier_baseline) {
    mo.method = "fourier-sfa";
    t.Run("map (Fourier-SFA)", [&] { MapFourierSfa(mapping, mo, out / "model_fourier"); });
    const auto fourier = t.Run("localize (Fourier-SFA)", [&] { return Localize(test, out / "model_fourier"); });
    WriteEstimates(out / "estimates_fourier.csv", fourier);
    estimates.insert(estimates.end(), fourier.begin(), fourier.end());
  }
  result.metrics = t.Run("evaluate and report", [&] {
    WriteReport(test, estimates, out / "report");
    return Evaluate(test, estimates);
  });
  result.table = MetricsMarkdown(result.metrics);
  result.report = final_out / "report" / "report.md";
  WriteFileAtomic(out / "summary.md", SummaryMarkdown(o, mapping, test, result));
  folder.Commit();
  return result;
}

}  // namespace slowmark
