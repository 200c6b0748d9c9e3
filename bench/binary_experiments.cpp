// The ICRA 2010 experiments (§IV-A..G) on simulated recordings, for issue 6. Run by
// bench/binary_experiments.sh, which renders the recordings and writes
// docs/results/binary_prior.md around this program's markdown body.
//
//   binary_experiments --data DIR --json OUT.json --markdown OUT.md [--loc NAME] [--val NAME] [--quick]
//
// DIR holds the recordings border_map, border_loc, border_val (1D location-ID experiments:
// the wire-guided border run, like the paper's car on its road) and random_map, random_loc
// (2D cells: the BinaryPrior as `slowmark localize` uses it). GIST rows are cached in
// DIR/<name>.gist<variant> (sfa model folders) so reruns skip the image work.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/progress.h"
#include "core/recording.h"
#include "localize/binary/binary_prior.h"
#include "localize/binary/bit_selection.h"
#include "core/model_folder.h"

namespace fs = std::filesystem;
using namespace slowmark;
using namespace slowmark::binary;

namespace {

struct Run {
  std::string name;
  Recording recording;
  Eigen::MatrixXd gist;
  std::vector<std::optional<bool>> moving;  // optical-flow motion bits
};

std::string GistKey(const GistOptions& g) {
  std::ostringstream s;
  s << g.width << "x" << g.height << "s" << g.scales << "o" << g.orientations << "g" << g.grid_rows
    << "x" << g.grid_cols << "sec" << g.sectors << "fc" << g.prefilter_fc << "be"
    << g.boundary_extension << "c" << g.circular;
  return s.str();
}

Run LoadRun(const fs::path& data, const std::string& name, const GistOptions& gist) {
  Run run;
  run.name = name;
  run.recording = ReadRecording(data / name);
  const fs::path cache = data / (name + ".gist" + (gist.sectors ? "_sectors" : "_plain"));
  if (fs::exists(cache / "model.json")) {
    const ModelReader r = ModelReader::Load(cache);
    if (r.Meta<std::string>(r.meta(), "key") == GistKey(gist)) {
      run.gist = r.Get("gist");
      run.moving.resize(size_t(run.gist.rows()));
      const Eigen::MatrixXd& m = r.Get("moving");
      for (long i = 0; i < m.rows(); ++i)
        if (m(i, 0) >= 0) run.moving[size_t(i)] = m(i, 0) > 0;
      return run;
    }
  }
  run.gist = ComputeRecordingGist(run.recording, gist, name + " gist");
  OpticalFlowMotion motion;
  Eigen::MatrixXd m(long(run.recording.frames.size()), 2);
  Progress progress(name + " motion bits", long(m.rows()), DefaultProgressOptions());
  for (long i = 0; i < m.rows(); ++i) {
    const auto bit = motion.Update(run.recording.LoadImage(size_t(i)));
    run.moving.push_back(bit);
    m(i, 0) = bit ? double(*bit) : -1.0;
    m(i, 1) = motion.last_median_flow();
    progress.Advance();
  }
  progress.Finish();
  ModelWriter w("gist-cache");
  w.meta()["key"] = GistKey(gist);
  w.Put("gist", run.gist);
  w.Put("moving", m);
  w.Save(cache);
  return run;
}

RunSequence Sequence(const Run& run, const CodeEncoder& encoder) {
  RunSequence s;
  s.codes = encoder.EncodeRows(run.gist);
  for (const FrameRecord& f : run.recording.frames) {
    s.truth.emplace_back(f.truth->x, f.truth->y);
    s.odometry.push_back(*f.odom);
  }
  s.moving = run.moving;
  return s;
}

BinaryMap LocationMap(const Run& run, const CodeEncoder& encoder, int lsh_tables = 0) {
  std::vector<Eigen::Vector2d> pos;
  for (const FrameRecord& f : run.recording.frames) pos.emplace_back(f.truth->x, f.truth->y);
  BinaryMapOptions o;
  o.bits = encoder.bits();
  o.lsh_tables = lsh_tables;
  return BinaryMap::FromLocations(encoder.EncodeRows(run.gist), pos, o);
}

SemanticHashingOptions Dbn(int bits) {
  SemanticHashingOptions o;
  o.bits = bits;
  return o;
}

double PathLength(const Recording& r) {
  double len = 0;
  for (size_t i = 1; i < r.frames.size(); ++i)
    len += std::hypot(r.frames[i].truth->x - r.frames[i - 1].truth->x,
                      r.frames[i].truth->y - r.frames[i - 1].truth->y);
  return len;
}

std::string F(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) try {
  fs::path data, json_out, md_out;
  bool quick = false;
  std::string loc_name = "border_loc", val_name = "border_val";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) data = argv[++i];
    else if (a == "--json" && i + 1 < argc) json_out = argv[++i];
    else if (a == "--markdown" && i + 1 < argc) md_out = argv[++i];
    else if (a == "--quick") quick = true;
    else if (a == "--loc" && i + 1 < argc) loc_name = argv[++i];
    else if (a == "--val" && i + 1 < argc) val_name = argv[++i];
    else throw UsageError("usage: binary_experiments --data DIR --json OUT --markdown OUT [--loc NAME] [--val NAME] [--quick]");
  }
  if (data.empty() || json_out.empty() || md_out.empty())
    throw UsageError("binary_experiments: --data, --json and --markdown are required");
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json J;
  std::ostringstream md;

  // --- Data -----------------------------------------------------------------------------
  GistOptions plain;  // the paper's 512-d GIST: along the border the heading is always the same
  const Run map = LoadRun(data, "border_map", plain);
  const Run loc = LoadRun(data, loc_name, plain);
  const Run val = LoadRun(data, val_name, plain);
  GistOptions sectors;
  sectors.sectors = 8;
  const Run map2 = LoadRun(data, "random_map", sectors);
  const Run loc2 = LoadRun(data, "random_loc", sectors);
  J["data"] = nlohmann::json::object();
  md << "## Data\n\n| run | frames | path (m) | use |\n|---|---|---|---|\n";
  for (const Run* r : {&map, &loc, &val, &map2, &loc2}) {
    J["data"][r->name] = {{"frames", r->recording.frames.size()}, {"path_m", PathLength(r->recording)}};
    md << "| " << r->name << " | " << r->recording.frames.size() << " | "
       << F(PathLength(r->recording), 0) << " | "
       << (r == &map ? "mapping (1D location IDs)" : r == &loc ? "localization (1D tasks)"
           : r == &val ? "validation (planned bit removal)" : r == &map2 ? "mapping (2D cells, BinaryPrior)"
           : "localization (2D, BinaryPrior)")
       << " |\n";
  }

  LocalizationTaskOptions tasks;  // 100 tasks x 100 viewpoints, every 2nd frame
  tasks.viewpoint_stride = 2;
  tasks.success_radius = 1.0;
  if (quick) tasks.tasks = 30;
  J["tasks"] = {{"tasks", tasks.tasks}, {"viewpoints", tasks.viewpoints},
                {"viewpoint_stride", tasks.viewpoint_stride}, {"success_radius_m", tasks.success_radius}};

  // --- Semantic hashing, K = 32 --------------------------------------------------------------
  auto t = std::chrono::steady_clock::now();
  SemanticHashingReport dbn_report;
  const SemanticHasher dbn32 = SemanticHasher::Train(map.gist, Dbn(32), &dbn_report);
  const double dbn_seconds = Seconds(t);
  const BinaryMap map32 = LocationMap(map, dbn32);
  const RunSequence loc32 = Sequence(loc, dbn32), val32 = Sequence(val, dbn32);
  J["dbn"] = {{"train_seconds", dbn_seconds},
              {"pretrain_first_last", nlohmann::json::array()},
              {"fine_tune_first_last", {dbn_report.fine_tune_loss.front(), dbn_report.fine_tune_loss.back()}},
              {"id_spacing_m", map32.id_spacing()}};
  for (const auto& e : dbn_report.pretrain_errors) J["dbn"]["pretrain_first_last"].push_back({e.front(), e.back()});
  md << "\nMapping run: " << map32.places() << " location IDs, " << F(map32.id_spacing(), 3)
     << " m apart. DBN 512-256-128-32 trained in " << F(dbn_seconds, 1)
     << " s; reconstruction MSE of the standardized GIST: pre-training RBM 1 "
     << F(dbn_report.pretrain_errors[0].front(), 3) << " → " << F(dbn_report.pretrain_errors[0].back(), 3)
     << ", fine-tuning " << F(dbn_report.fine_tune_loss.front(), 3) << " → "
     << F(dbn_report.fine_tune_loss.back(), 3) << ".\n";

  // --- §IV-A: success ratio vs particles (per c_L) --------------------------------------------
  const std::vector<int> particle_counts = quick ? std::vector<int>{1000, 10000}
                                                 : std::vector<int>{1000, 3000, 10000, 30000, 100000};
  const std::vector<double> c_ls = {2, 4, 8};
  md << "\n## Success ratio vs number of particles (§IV-A, Fig. 5 left)\n\n"
     << "Semantic hashing, K = 32, odometry motion update, " << tasks.tasks << " tasks × "
     << tasks.viewpoints << " viewpoints; success = final error < " << F(tasks.success_radius, 1)
     << " m. Cells: success ratio (median final error, m).\n\n| particles |";
  for (double c : c_ls) md << " c_L = " << c << " |";
  md << "\n|---|";
  for (size_t i = 0; i < c_ls.size(); ++i) md << "---|";
  md << "\n";
  J["particles"] = nlohmann::json::array();
  std::map<double, double> success_at_10k;
  for (int n : particle_counts) {
    md << "| " << n << " |";
    for (double c : c_ls) {
      LocalizationTaskOptions o = tasks;
      o.filter.particles = n;
      o.filter.c_l = c;
      const TaskReport r = RunLocalizationTasks(map32, loc32, o);
      if (n == 10000) success_at_10k[c] = r.success_ratio;
      J["particles"].push_back({{"particles", n}, {"c_l", c}, {"success", r.success_ratio},
                                {"median_final_error_m", r.median_final_error},
                                {"seconds_per_viewpoint", r.seconds_per_viewpoint}});
      md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "particles " << n << " c_L " << c << ": " << r.success_ratio << "\n";
    }
    md << "\n";
  }
  double best_c = 2;
  for (const auto& [c, s] : success_at_10k)
    if (s > success_at_10k[best_c]) best_c = c;
  J["best_c_l"] = best_c;

  // Motion bits instead of odometry (§III-A).
  {
    LocalizationTaskOptions o = tasks;
    o.filter.c_l = best_c;
    o.use_odometry = false;
    const TaskReport r = RunLocalizationTasks(map32, loc32, o);
    int moving = 0, known = 0;
    for (const auto& m : loc.moving)
      if (m) ++known, moving += *m;
    J["motion_bits"] = {{"success", r.success_ratio}, {"median_final_error_m", r.median_final_error},
                        {"moving_share", double(moving) / std::max(known, 1)}};
    md << "\nWith optical-flow motion bits instead of odometry (c_L = " << best_c
       << ", 10,000 particles): success ratio " << F(r.success_ratio) << ", median final error "
       << F(r.median_final_error) << " m (" << F(100.0 * moving / std::max(known, 1), 0)
       << " % of the frames flagged as moving).\n";
  }

  // --- Success ratio vs bits ---------------------------------------------------------------
  md << "\n## Success ratio vs number of bits (§IV-A, Fig. 5 right)\n\n10,000 particles. "
        "Cells: success ratio (median final error, m).\n\n| bits | c_L = 2 | c_L = 8"
        " | bytes per landmark |\n|---|---|---|---|\n";
  J["bits"] = nlohmann::json::array();
  const std::vector<int> bit_counts = quick ? std::vector<int>{16, 32} : std::vector<int>{8, 16, 24, 32, 48, 64};
  for (int k : bit_counts) {
    const SemanticHasher h = k == 32 ? dbn32 : SemanticHasher::Train(map.gist, Dbn(k));
    const BinaryMap m = LocationMap(map, h);
    const RunSequence s = Sequence(loc, h);
    md << "| " << k << " |";
    for (double c : {2.0, 8.0}) {
      LocalizationTaskOptions o = tasks;
      o.filter.c_l = c;
      const TaskReport r = RunLocalizationTasks(m, s, o);
      J["bits"].push_back({{"bits", k}, {"c_l", c}, {"success", r.success_ratio},
                           {"median_final_error_m", r.median_final_error}});
      md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "bits " << k << " c_L " << c << ": " << r.success_ratio << "\n";
    }
    md << " " << F(m.BytesPerPlace(), 0) << " |\n";
  }

  // --- §IV-D/E: random vs planned removal --------------------------------------------------
  const std::vector<int> removed = quick ? std::vector<int>{0, 8, 16} : std::vector<int>{0, 4, 8, 12, 16, 20, 24};
  LocalizationTaskOptions eval = tasks;
  eval.filter.c_l = best_c;
  LocalizationTaskOptions plan = eval;  // simulated experiences on the validation run
  plan.tasks = quick ? 10 : 30;
  plan.filter.particles = 2000;
  plan.random_seed = 99;
  t = std::chrono::steady_clock::now();
  std::vector<double> plan_scores;
  const std::vector<int> planned = PlannedRemovalOrder(map32, val32, plan, removed.back(), &plan_scores);
  const double plan_seconds = Seconds(t);
  const std::vector<uint64_t> random_seeds = {1, 2, 3};
  md << "\n## Random vs planned removal of binary maps (§IV-D, §IV-E, Fig. 8a)\n\n"
     << "K = 32, c_L = " << best_c << ", 10,000 particles on the localization run. Planned: greedy "
     << "backward elimination scored by " << plan.tasks << " virtual tasks (2,000 particles) on the "
     << "validation run (" << F(plan_seconds, 0) << " s). Random: mean of " << random_seeds.size()
     << " random orders. Cells: success ratio.\n\n| ΔK | K' | random | planned | bytes per landmark |\n|---|---|---|---|---|\n";
  J["removal"] = {{"planned_order", planned}, {"planned_validation_scores", plan_scores},
                  {"plan_seconds", plan_seconds}, {"rows", nlohmann::json::array()}};
  for (int dk : removed) {
    double random_mean = 0;
    for (uint64_t seed : random_seeds) {
      BinaryMap m = map32;
      m.SetActiveMask(MaskAfterRemoval(32, RandomRemovalOrder(32, seed), dk));
      random_mean += RunLocalizationTasks(m, loc32, eval).success_ratio / double(random_seeds.size());
    }
    BinaryMap m = map32;
    m.SetActiveMask(MaskAfterRemoval(32, planned, dk));
    const TaskReport p = RunLocalizationTasks(m, loc32, eval);
    J["removal"]["rows"].push_back({{"removed", dk}, {"random", random_mean}, {"planned", p.success_ratio}});
    md << "| " << dk << " | " << 32 - dk << " | " << F(random_mean) << " | " << F(p.success_ratio)
       << " | " << F((32 - dk) / 8.0, 1) << " |\n";
    std::cerr << "removal " << dk << ": random " << random_mean << " planned " << p.success_ratio << "\n";
  }

  // --- §IV-F: semantic hashing vs LSH over K and L ------------------------------------------
  md << "\n## Semantic hashing vs LSH (§IV-F, Fig. 8b)\n\n"
     << "LSH with L tables of K bits (K · L ≤ 64, one machine word), likelihood eq. (4) over all "
        "K · L bits, sensor resetting from exact key matches in any table; c_L = " << best_c
     << ", 10,000 particles. Cells: success ratio (median final error, m).\n\n| K \\ L | 1 | 2 | 4 | 8 |\n|---|---|---|---|---|\n";
  J["lsh"] = nlohmann::json::array();
  const std::vector<int> lsh_k = quick ? std::vector<int>{8} : std::vector<int>{4, 8, 16};
  for (int k : lsh_k) {
    md << "| " << k << " |";
    for (int l : {1, 2, 4, 8}) {
      if (k * l > 64) {
        md << " – |";
        continue;
      }
      LshOptions lo;
      lo.bits_per_table = k;
      lo.tables = l;
      const LshHasher h = LshHasher::Train(map.gist, lo);
      const BinaryMap m = LocationMap(map, h, l);
      const TaskReport r = RunLocalizationTasks(m, Sequence(loc, h), eval);
      J["lsh"].push_back({{"K", k}, {"L", l}, {"success", r.success_ratio},
                          {"median_final_error_m", r.median_final_error}});
      md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "lsh K " << k << " L " << l << ": " << r.success_ratio << "\n";
    }
    md << "\n";
  }
  md << "\nSemantic hashing K = 32 at the same settings: " << F(success_at_10k[best_c]) << ".\n";

  // --- §IV-G: memory and time -----------------------------------------------------------------
  {
    LocalizationTaskOptions o = eval;
    o.threads = 1;
    o.tasks = 20;
    const TaskReport r = RunLocalizationTasks(map32, loc32, o);
    J["resources"] = {{"dbn_parameter_bytes", dbn32.ParameterBytes()},
                      {"code_bytes_per_landmark", map32.BytesPerPlace()},
                      {"map_code_bytes", map32.CodeBytes()},
                      {"index_bytes", map32.IndexBytes()},
                      {"seconds_per_viewpoint_10k_one_thread", r.seconds_per_viewpoint}};
    md << "\n## Memory and time (§IV-G)\n\n"
       << "- Vocabulary (DBN encoder, float64): " << F(dbn32.ParameterBytes() / 1e6, 2) << " MB.\n"
       << "- Words: " << F(map32.BytesPerPlace(), 0) << " bytes per landmark (32 bits); the whole "
       << map32.places() << "-landmark map " << map32.CodeBytes() << " bytes; its hash table "
       << F(map32.IndexBytes() / 1e6, 2) << " MB (S = 1 MB + 16 bytes per entry).\n"
       << "- Particle filter with 10,000 particles, one thread, inside the task runner: "
       << F(1e3 * r.seconds_per_viewpoint, 3) << " ms per viewpoint (Google Benchmark figures below).\n";
  }

  // --- 2D cells: the BinaryPrior as the fusion uses it -----------------------------------------
  {
    BinaryPriorOptions po;
    po.gist = sectors;
    po.filter.c_l = best_c;
    std::vector<std::optional<Pose2>> truth;
    for (const FrameRecord& f : map2.recording.frames) truth.push_back(f.truth);
    const BinaryPrior prior = BinaryPrior::Train(map2.gist, truth, po);
    const std::vector<Code> codes = prior.encoder().EncodeRows(loc2.gist);
    md << "\n## The BinaryPrior on 2D cells (random traversal; what `localize --prior binary` gets)\n\n"
       << "Mapping on random_map (" << prior.map().known_places().size() << " known 0.5 m cells), "
       << "yaw-invariant sector GIST (8 sectors, 640-d), semantic hashing K = 32, c_L = " << best_c
       << ", 10,000 particles, gates: spread ≤ " << po.max_spread << " m, mode mass ≥ " << po.min_mass
       << ". Tracker run over all " << codes.size() << " frames of random_loc from a uniform start.\n\n"
       << "| motion update | frames with an estimate | median error (m) | 90th pct (m) | tasks: success ratio |\n|---|---|---|---|---|\n";
    J["prior2d"] = nlohmann::json::array();
    for (const bool odometry : {true, false}) {
      BinaryPriorTracker tracker(prior, 3);
      std::vector<double> errors;
      for (size_t i = 0; i < codes.size(); ++i) {
        const FrameRecord& f = loc2.recording.frames[i];
        const auto e = tracker.Update(codes[i], odometry ? f.odom : std::nullopt, loc2.moving[i]);
        if (e) errors.push_back((e->position - Eigen::Vector2d(f.truth->x, f.truth->y)).norm());
      }
      std::sort(errors.begin(), errors.end());
      const double median = errors.empty() ? -1 : errors[errors.size() / 2];
      const double p90 = errors.empty() ? -1 : errors[errors.size() * 9 / 10];
      RunSequence s;
      s.codes = codes;
      for (const FrameRecord& f : loc2.recording.frames) {
        s.truth.emplace_back(f.truth->x, f.truth->y);
        s.odometry.push_back(*f.odom);
      }
      s.moving = loc2.moving;
      LocalizationTaskOptions o = tasks;
      o.filter = po.filter;
      o.use_odometry = odometry;
      const TaskReport r = RunLocalizationTasks(prior.map(), s, o);
      J["prior2d"].push_back({{"odometry", odometry}, {"estimate_share", double(errors.size()) / codes.size()},
                              {"median_error_m", median}, {"p90_error_m", p90}, {"task_success", r.success_ratio}});
      md << "| " << (odometry ? "odometry" : "optical-flow motion bits") << " | "
         << F(100.0 * errors.size() / codes.size(), 0) << " % | " << F(median) << " | " << F(p90)
         << " | " << F(r.success_ratio) << " |\n";
    }
  }
  J["seconds_total"] = Seconds(t0);
  md << "\nTotal experiment time: " << F(Seconds(t0), 0) << " s.\n";
  WriteFileAtomic(json_out, J.dump(2) + "\n");
  WriteFileAtomic(md_out, md.str());
  return 0;
} catch (const std::exception& e) {
  std::cerr << "binary_experiments: " << e.what() << "\n";
  return 1;
}
