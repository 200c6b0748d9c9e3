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

// What the experiments share: the runs, the task settings, the K = 32 hasher and its maps,
// and the JSON and markdown being written.
struct Experiments {
  bool quick = false;
  Run map, loc, val, map2, loc2;
  GistOptions sectors;
  LocalizationTaskOptions tasks;
  SemanticHasher dbn32;
  BinaryMap map32;
  RunSequence loc32, val32;
  double best_c = 2;
  std::map<double, double> success_at_10k;  // c_L -> success ratio with 10,000 particles
  nlohmann::json J;
  std::ostringstream md;
};

struct Args {
  fs::path data, json_out, md_out;
  bool quick = false;
  std::string loc_name = "border_loc", val_name = "border_val";
};

Args ParseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--data" && i + 1 < argc) a.data = argv[++i];
    else if (s == "--json" && i + 1 < argc) a.json_out = argv[++i];
    else if (s == "--markdown" && i + 1 < argc) a.md_out = argv[++i];
    else if (s == "--quick") a.quick = true;
    else if (s == "--loc" && i + 1 < argc) a.loc_name = argv[++i];
    else if (s == "--val" && i + 1 < argc) a.val_name = argv[++i];
    else throw UsageError("usage: binary_experiments --data DIR --json OUT --markdown OUT [--loc NAME] [--val NAME] [--quick]");
  }
  if (a.data.empty() || a.json_out.empty() || a.md_out.empty())
    throw UsageError("binary_experiments: --data, --json and --markdown are required");
  return a;
}

// The five runs and the task settings (100 tasks x 100 viewpoints, every 2nd frame).
void LoadData(const Args& a, Experiments* x) {
  GistOptions plain;  // the paper's 512-d GIST: along the border the heading is always the same
  x->quick = a.quick;
  x->map = LoadRun(a.data, "border_map", plain);
  x->loc = LoadRun(a.data, a.loc_name, plain);
  x->val = LoadRun(a.data, a.val_name, plain);
  x->sectors.sectors = 8;
  x->map2 = LoadRun(a.data, "random_map", x->sectors);
  x->loc2 = LoadRun(a.data, "random_loc", x->sectors);
  x->J["data"] = nlohmann::json::object();
  x->md << "## Data\n\n| run | frames | path (m) | use |\n|---|---|---|---|\n";
  for (const Run* r : {&x->map, &x->loc, &x->val, &x->map2, &x->loc2}) {
    x->J["data"][r->name] = {{"frames", r->recording.frames.size()}, {"path_m", PathLength(r->recording)}};
    x->md << "| " << r->name << " | " << r->recording.frames.size() << " | " << F(PathLength(r->recording), 0) << " | "
          << (r == &x->map ? "mapping (1D location IDs)" : r == &x->loc ? "localization (1D tasks)"
              : r == &x->val ? "validation (planned bit removal)" : r == &x->map2 ? "mapping (2D cells, BinaryPrior)"
              : "localization (2D, BinaryPrior)")
          << " |\n";
  }
  x->tasks.viewpoint_stride = 2;
  x->tasks.success_radius = 1.0;
  if (a.quick) x->tasks.tasks = 30;
  const LocalizationTaskOptions& t = x->tasks;
  x->J["tasks"] = {{"tasks", t.tasks}, {"viewpoints", t.viewpoints},
                   {"viewpoint_stride", t.viewpoint_stride}, {"success_radius_m", t.success_radius}};
}

// Semantic hashing, K = 32: the DBN and the location map the later experiments share.
void TrainDbn32(Experiments* x) {
  const auto t = std::chrono::steady_clock::now();
  SemanticHashingReport r;
  x->dbn32 = SemanticHasher::Train(x->map.gist, Dbn(32), &r);
  const double seconds = Seconds(t);
  x->map32 = LocationMap(x->map, x->dbn32);
  x->loc32 = Sequence(x->loc, x->dbn32);
  x->val32 = Sequence(x->val, x->dbn32);
  x->J["dbn"] = {{"train_seconds", seconds},
                 {"pretrain_first_last", nlohmann::json::array()},
                 {"fine_tune_first_last", {r.fine_tune_loss.front(), r.fine_tune_loss.back()}},
                 {"id_spacing_m", x->map32.id_spacing()}};
  for (const auto& e : r.pretrain_errors) x->J["dbn"]["pretrain_first_last"].push_back({e.front(), e.back()});
  x->md << "\nMapping run: " << x->map32.places() << " location IDs, " << F(x->map32.id_spacing(), 3)
        << " m apart. DBN 512-256-128-32 trained in " << F(seconds, 1)
        << " s; reconstruction MSE of the standardized GIST: pre-training RBM 1 " << F(r.pretrain_errors[0].front(), 3)
        << " → " << F(r.pretrain_errors[0].back(), 3) << ", fine-tuning " << F(r.fine_tune_loss.front(), 3) << " → "
        << F(r.fine_tune_loss.back(), 3) << ".\n";
}

// §IV-A: success ratio against the number of particles, per c_L (Fig. 5 left); sets best_c.
void SuccessAgainstParticles(Experiments* x) {
  const std::vector<int> particle_counts = x->quick ? std::vector<int>{1000, 10000}
                                                    : std::vector<int>{1000, 3000, 10000, 30000, 100000};
  const std::vector<double> c_ls = {2, 4, 8};
  const LocalizationTaskOptions& tasks = x->tasks;
  x->md << "\n## Success ratio vs number of particles (§IV-A, Fig. 5 left)\n\n"
        << "Semantic hashing, K = 32, odometry motion update, " << tasks.tasks << " tasks × " << tasks.viewpoints
        << " viewpoints; success = final error < " << F(tasks.success_radius, 1)
        << " m. Cells: success ratio (median final error, m).\n\n| particles |";
  for (double c : c_ls) x->md << " c_L = " << c << " |";
  x->md << "\n|---|";
  for (size_t i = 0; i < c_ls.size(); ++i) x->md << "---|";
  x->md << "\n";
  x->J["particles"] = nlohmann::json::array();
  for (int n : particle_counts) {
    x->md << "| " << n << " |";
    for (double c : c_ls) {
      LocalizationTaskOptions o = tasks;
      o.filter.particles = n;
      o.filter.c_l = c;
      const TaskReport r = RunLocalizationTasks(x->map32, x->loc32, o);
      if (n == 10000) x->success_at_10k[c] = r.success_ratio;
      x->J["particles"].push_back({{"particles", n}, {"c_l", c}, {"success", r.success_ratio},
                                   {"median_final_error_m", r.median_final_error},
                                   {"seconds_per_viewpoint", r.seconds_per_viewpoint}});
      x->md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "particles " << n << " c_L " << c << ": " << r.success_ratio << "\n";
    }
    x->md << "\n";
  }
  x->best_c = 2;
  for (const auto& [c, s] : x->success_at_10k)
    if (s > x->success_at_10k[x->best_c]) x->best_c = c;
  x->J["best_c_l"] = x->best_c;
}

// §III-A: optical-flow motion bits instead of odometry.
void MotionBits(Experiments* x) {
  LocalizationTaskOptions o = x->tasks;
  o.filter.c_l = x->best_c;
  o.use_odometry = false;
  const TaskReport r = RunLocalizationTasks(x->map32, x->loc32, o);
  int moving = 0, known = 0;
  for (const auto& m : x->loc.moving)
    if (m) ++known, moving += *m;
  x->J["motion_bits"] = {{"success", r.success_ratio}, {"median_final_error_m", r.median_final_error},
                         {"moving_share", double(moving) / std::max(known, 1)}};
  x->md << "\nWith optical-flow motion bits instead of odometry (c_L = " << x->best_c
        << ", 10,000 particles): success ratio " << F(r.success_ratio) << ", median final error "
        << F(r.median_final_error) << " m (" << F(100.0 * moving / std::max(known, 1), 0)
        << " % of the frames flagged as moving).\n";
}

// §IV-A: success ratio against the number of bits (Fig. 5 right).
void SuccessAgainstBits(Experiments* x) {
  x->md << "\n## Success ratio vs number of bits (§IV-A, Fig. 5 right)\n\n10,000 particles. "
           "Cells: success ratio (median final error, m).\n\n| bits | c_L = 2 | c_L = 8"
           " | bytes per landmark |\n|---|---|---|---|\n";
  x->J["bits"] = nlohmann::json::array();
  const std::vector<int> bit_counts = x->quick ? std::vector<int>{16, 32} : std::vector<int>{8, 16, 24, 32, 48, 64};
  for (int k : bit_counts) {
    const SemanticHasher h = k == 32 ? x->dbn32 : SemanticHasher::Train(x->map.gist, Dbn(k));
    const BinaryMap m = LocationMap(x->map, h);
    const RunSequence s = Sequence(x->loc, h);
    x->md << "| " << k << " |";
    for (double c : {2.0, 8.0}) {
      LocalizationTaskOptions o = x->tasks;
      o.filter.c_l = c;
      const TaskReport r = RunLocalizationTasks(m, s, o);
      x->J["bits"].push_back({{"bits", k}, {"c_l", c}, {"success", r.success_ratio},
                              {"median_final_error_m", r.median_final_error}});
      x->md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "bits " << k << " c_L " << c << ": " << r.success_ratio << "\n";
    }
    x->md << " " << F(m.BytesPerPlace(), 0) << " |\n";
  }
}

// The task settings of the experiments after the particle sweep: c_L = best_c.
LocalizationTaskOptions EvalTasks(const Experiments& x) {
  LocalizationTaskOptions eval = x.tasks;
  eval.filter.c_l = x.best_c;
  return eval;
}

// §IV-D/E: random against planned removal of binary maps (Fig. 8a).
void RemovalOfBits(Experiments* x) {
  const std::vector<int> removed = x->quick ? std::vector<int>{0, 8, 16} : std::vector<int>{0, 4, 8, 12, 16, 20, 24};
  const LocalizationTaskOptions eval = EvalTasks(*x);
  LocalizationTaskOptions plan = eval;  // simulated experiences on the validation run
  plan.tasks = x->quick ? 10 : 30;
  plan.filter.particles = 2000;
  plan.random_seed = 99;
  const auto t = std::chrono::steady_clock::now();
  std::vector<double> plan_scores;
  const std::vector<int> planned = PlannedRemovalOrder(x->map32, x->val32, plan, removed.back(), &plan_scores);
  const double plan_seconds = Seconds(t);
  const std::vector<uint64_t> random_seeds = {1, 2, 3};
  x->md << "\n## Random vs planned removal of binary maps (§IV-D, §IV-E, Fig. 8a)\n\n"
        << "K = 32, c_L = " << x->best_c << ", 10,000 particles on the localization run. Planned: greedy "
        << "backward elimination scored by " << plan.tasks << " virtual tasks (2,000 particles) on the "
        << "validation run (" << F(plan_seconds, 0) << " s). Random: mean of " << random_seeds.size()
        << " random orders. Cells: success ratio.\n\n| ΔK | K' | random | planned | bytes per landmark |\n|---|---|---|---|---|\n";
  x->J["removal"] = {{"planned_order", planned}, {"planned_validation_scores", plan_scores},
                     {"plan_seconds", plan_seconds}, {"rows", nlohmann::json::array()}};
  for (int dk : removed) {
    double random_mean = 0;
    for (uint64_t seed : random_seeds) {
      BinaryMap m = x->map32;
      m.SetActiveMask(MaskAfterRemoval(32, RandomRemovalOrder(32, seed), dk));
      random_mean += RunLocalizationTasks(m, x->loc32, eval).success_ratio / double(random_seeds.size());
    }
    BinaryMap m = x->map32;
    m.SetActiveMask(MaskAfterRemoval(32, planned, dk));
    const TaskReport p = RunLocalizationTasks(m, x->loc32, eval);
    x->J["removal"]["rows"].push_back({{"removed", dk}, {"random", random_mean}, {"planned", p.success_ratio}});
    x->md << "| " << dk << " | " << 32 - dk << " | " << F(random_mean) << " | " << F(p.success_ratio) << " | "
          << F((32 - dk) / 8.0, 1) << " |\n";
    std::cerr << "removal " << dk << ": random " << random_mean << " planned " << p.success_ratio << "\n";
  }
}

// §IV-F: semantic hashing against LSH over K and L (Fig. 8b).
void HashingAgainstLsh(Experiments* x) {
  const LocalizationTaskOptions eval = EvalTasks(*x);
  x->md << "\n## Semantic hashing vs LSH (§IV-F, Fig. 8b)\n\n"
        << "LSH with L tables of K bits (K · L ≤ 64, one machine word), likelihood eq. (4) over all "
           "K · L bits, sensor resetting from exact key matches in any table; c_L = " << x->best_c
        << ", 10,000 particles. Cells: success ratio (median final error, m).\n\n| K \\ L | 1 | 2 | 4 | 8 |\n|---|---|---|---|---|\n";
  x->J["lsh"] = nlohmann::json::array();
  const std::vector<int> lsh_k = x->quick ? std::vector<int>{8} : std::vector<int>{4, 8, 16};
  for (int k : lsh_k) {
    x->md << "| " << k << " |";
    for (int l : {1, 2, 4, 8}) {
      if (k * l > 64) {
        x->md << " – |";
        continue;
      }
      LshOptions lo;
      lo.bits_per_table = k;
      lo.tables = l;
      const LshHasher h = LshHasher::Train(x->map.gist, lo);
      const BinaryMap m = LocationMap(x->map, h, l);
      const TaskReport r = RunLocalizationTasks(m, Sequence(x->loc, h), eval);
      x->J["lsh"].push_back({{"K", k}, {"L", l}, {"success", r.success_ratio}, {"median_final_error_m", r.median_final_error}});
      x->md << " " << F(r.success_ratio) << " (" << F(r.median_final_error) << ") |";
      std::cerr << "lsh K " << k << " L " << l << ": " << r.success_ratio << "\n";
    }
    x->md << "\n";
  }
  x->md << "\nSemantic hashing K = 32 at the same settings: " << F(x->success_at_10k[x->best_c]) << ".\n";
}

// §IV-G: memory and time.
void MemoryAndTime(Experiments* x) {
  LocalizationTaskOptions o = EvalTasks(*x);
  o.threads = 1;
  o.tasks = 20;
  const TaskReport r = RunLocalizationTasks(x->map32, x->loc32, o);
  const BinaryMap& m = x->map32;
  x->J["resources"] = {{"dbn_parameter_bytes", x->dbn32.ParameterBytes()},
                       {"code_bytes_per_landmark", m.BytesPerPlace()},
                       {"map_code_bytes", m.CodeBytes()},
                       {"index_bytes", m.IndexBytes()},
                       {"seconds_per_viewpoint_10k_one_thread", r.seconds_per_viewpoint}};
  x->md << "\n## Memory and time (§IV-G)\n\n"
        << "- Vocabulary (DBN encoder, float64): " << F(x->dbn32.ParameterBytes() / 1e6, 2) << " MB.\n"
        << "- Words: " << F(m.BytesPerPlace(), 0) << " bytes per landmark (32 bits); the whole " << m.places()
        << "-landmark map " << m.CodeBytes() << " bytes; its hash table " << F(m.IndexBytes() / 1e6, 2)
        << " MB (S = 1 MB + 16 bytes per entry).\n"
        << "- Particle filter with 10,000 particles, one thread, inside the task runner: "
        << F(1e3 * r.seconds_per_viewpoint, 3) << " ms per viewpoint (Google Benchmark figures below).\n";
}

// The BinaryPrior on 2D cells, as the fusion uses it: tracker errors and task success, with
// odometry and with motion bits.
void PriorOn2dCells(Experiments* x) {
  BinaryPriorOptions po;
  po.gist = x->sectors;
  po.filter.c_l = x->best_c;
  std::vector<std::optional<Pose2>> truth;
  for (const FrameRecord& f : x->map2.recording.frames) truth.push_back(f.truth);
  const BinaryPrior prior = BinaryPrior::Train(x->map2.gist, truth, po);
  const Run& loc2 = x->loc2;
  const std::vector<Code> codes = prior.encoder().EncodeRows(loc2.gist);
  x->md << "\n## The BinaryPrior on 2D cells (random traversal; what `localize --prior binary` gets)\n\n"
        << "Mapping on random_map (" << prior.map().known_places().size() << " known 0.5 m cells), "
        << "yaw-invariant sector GIST (8 sectors, 640-d), semantic hashing K = 32, c_L = " << x->best_c
        << ", 10,000 particles, gates: spread ≤ " << po.max_spread << " m, mode mass ≥ " << po.min_mass
        << ". Tracker run over all " << codes.size() << " frames of random_loc from a uniform start.\n\n"
        << "| motion update | frames with an estimate | median error (m) | 90th pct (m) | tasks: success ratio |\n"
           "|---|---|---|---|---|\n";
  x->J["prior2d"] = nlohmann::json::array();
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
    LocalizationTaskOptions o = x->tasks;
    o.filter = po.filter;
    o.use_odometry = odometry;
    const TaskReport r = RunLocalizationTasks(prior.map(), s, o);
    x->J["prior2d"].push_back({{"odometry", odometry}, {"estimate_share", double(errors.size()) / codes.size()},
                               {"median_error_m", median}, {"p90_error_m", p90}, {"task_success", r.success_ratio}});
    x->md << "| " << (odometry ? "odometry" : "optical-flow motion bits") << " | "
          << F(100.0 * errors.size() / codes.size(), 0) << " % | " << F(median) << " | " << F(p90) << " | "
          << F(r.success_ratio) << " |\n";
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const Args args = ParseArgs(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  Experiments x;
  LoadData(args, &x);
  TrainDbn32(&x);
  SuccessAgainstParticles(&x);
  MotionBits(&x);
  SuccessAgainstBits(&x);
  RemovalOfBits(&x);
  HashingAgainstLsh(&x);
  MemoryAndTime(&x);
  PriorOn2dCells(&x);
  x.J["seconds_total"] = Seconds(t0);
  x.md << "\nTotal experiment time: " << F(Seconds(t0), 0) << " s.\n";
  WriteFileAtomic(args.json_out, x.J.dump(2) + "\n");
  WriteFileAtomic(args.md_out, x.md.str());
  return 0;
} catch (const std::exception& e) {
  std::cerr << "binary_experiments: " << e.what() << "\n";
  return 1;
}
