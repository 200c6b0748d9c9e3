// slowmark zones: which part of the garden am I in? Bag-of-words zone recognition with
// interactive learning (ICRA 2007; localize/zones/, docs/zones.md):
//   zones learn  localize at every --every-th frame and learn only from the wrong or undecided
//                ones, with the zone the user types (--interactive) or the recording's zone column
//   zones eval   localize every frame with the model unchanged: results.csv and the confusion
//                matrix with a no-decision column (the paper's Table I)
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/recording.h"
#include "localize/zones/zone_session.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct ZonesLearnArgs {
  std::string recording, out, model;
  bool interactive = false, force = false;
  zones::ZoneModelOptions model_options;
  zones::LearnOptions learn;
};

struct ZonesEvalArgs {
  std::string recording, model, out, matrix;
  zones::EvaluateOptions eval;
};

void AddVotingOptions(CLI::App* cmd, zones::VotingOptions* v) {
  cmd->add_option("--max-images", v->max_images, "Images one localization may use (this frame and the next ones)")
      ->capture_default_str();
  cmd->add_option("--frame-step", v->frame_step, "The further images are frames k + step, k + 2 step, ...")
      ->capture_default_str();
  cmd->add_option("--first-quality", v->first_level_quality,
                  "A feature space's winner votes at the second level from this first-level quality on, 0..1")
      ->capture_default_str();
  cmd->add_option("--min-words", v->min_words, "... and when at least this many words voted")->capture_default_str();
  cmd->add_option("--max-zone-share", v->max_zone_share,
                  "A word seen in more than this share of the zones does not vote (1: only words seen in every zone "
                  "are silent, the paper's rule)")
      ->capture_default_str();
  cmd->add_option("--decision-quality", v->decision_quality, "Second-level quality that decides the zone, 0..1")
      ->capture_default_str();
}

std::string WordCounts(const zones::ZoneModel& m) {
  return std::to_string(m.dictionary(zones::Space::kSift).size()) + " SIFT, " +
         std::to_string(m.dictionary(zones::Space::kHue).size()) + " hue, " +
         std::to_string(m.dictionary(zones::Space::kGrey).size()) + " grey words";
}

void RunZonesLearn(CLI::App* cmd, const ZonesLearnArgs& a) {
  const Recording rec = ReadRecording(a.recording);
  zones::ZoneModel model(a.model_options);
  if (!a.model.empty()) {
    for (const char* flag : {"--sift-threshold", "--hue-threshold", "--grey-threshold", "--sift-features", "--sift-scale",
                             "--hue-min-saturation", "--hue-min-value", "--hue-min-coloured", "--forest-trees",
                             "--forest-checks"})
      if (cmd->get_option(flag)->count() > 0)
        throw UsageError(std::string("zones learn: ") + flag + " is fixed by the model being continued (--model " +
                         a.model + ")");
    model = zones::ZoneModel::Load(a.model);
  }
  std::unique_ptr<zones::ZoneAnswerer> answerer;
  zones::LearnOptions learn = a.learn;
  if (a.interactive) {
    answerer = std::make_unique<zones::StreamAnswerer>(std::cin, std::cerr, "stdin", isatty(0) != 0);
    learn.progress = false;  // the questions take the terminal
  } else {
    answerer = std::make_unique<zones::OracleAnswerer>(rec);
  }
  const zones::LearnReport r = zones::LearnZones(rec, &model, answerer.get(), learn);
  model.learning()["runs"].push_back({{"recording", a.recording},
                                      {"answers_from", a.interactive ? "stdin" : "zone column"},
                                      {"every", learn.every},
                                      {"questions", r.questions},
                                      {"confirmed", r.confirmed},
                                      {"corrected", r.corrected},
                                      {"undecided", r.undecided},
                                      {"skipped", r.skipped},
                                      {"answers", r.answers()},
                                      {"images_learned", r.images_learned},
                                      {"new_words", r.new_words}});
  model.Save(a.out, a.force);
  std::printf("zones learn: %d localizations asked about: %d confirmed, %d wrong and %d undecided answered with the "
              "zone, %d skipped\n",
              r.questions, r.confirmed, r.corrected, r.undecided, r.skipped);
  std::printf("answers asked for: %d (zone names given; plus %d confirmations)\n", r.answers(), r.confirmed);
  std::printf("learned from %ld images: %ld new words; the model has %zu zones and %s\n", r.images_learned,
              r.new_words, model.zones().size(), WordCounts(model).c_str());
  Wrote() << "wrote " << a.out << "\n";
}

void RunZonesEval(const ZonesEvalArgs& a) {
  const Recording rec = ReadRecording(a.recording);
  const zones::ZoneModel model = zones::ZoneModel::Load(a.model);
  if (model.zones().empty()) throw Error(a.model + "/model.json: field 'zones': the model has learned no zone yet");
  const std::vector<zones::ZoneResult> results = zones::EvaluateZones(rec, model, a.eval);
  const zones::ConfusionMatrix matrix = zones::ZoneConfusion(results, model.zones());
  WriteFileAtomic(a.out, zones::ZoneResultsCsv(results));
  if (!a.matrix.empty()) WriteFileAtomic(a.matrix, zones::ConfusionCsv(matrix));
  double images = 0;
  for (const zones::ZoneResult& r : results) images += r.images_used;
  std::printf("%s", zones::ConfusionText(matrix).c_str());
  std::printf("mean images per localization: %s\n", FormatFixed(images / double(std::max<size_t>(1, results.size())), 2).c_str());
  Wrote() << "wrote " << a.out << ": " << results.size() << " frames\n";
  if (!a.matrix.empty()) Wrote() << "wrote " << a.matrix << "\n";
}

void AddZonesLearnCommand(CLI::App* group) {
  auto a = std::make_shared<ZonesLearnArgs>();
  CLI::App* c = group->add_subcommand(
      "learn",
      "Localize at every --every-th frame and learn only from the wrong or undecided localizations, with the zone "
      "the user names (--interactive) or the recording's zone column (an oracle user)");
  Input(c->add_option("--recording", a->recording, "Recording to learn from"))->required();
  Output(c->add_option("--out", a->out, "Zone model folder to write"))->required();
  Input(c->add_option("--model", a->model, "Zone model to continue learning into (it is not changed; --out gets the result)"));
  c->add_flag("--interactive", a->interactive,
              "Ask for every localization: shows the frame's image and the guess, reads y, the right zone's name, or - "
              "to skip, one line each from stdin (answers may be piped in)");
  c->add_option("--zone", a->learn.extra_zones,
                "A zone name an answer may use besides the model's and the recording's (repeat for several)");
  c->add_option("--every", a->learn.every, "A localization starts at every this many frames")->capture_default_str();
  AddVotingOptions(c, &a->learn.voting);
  c->add_option("--sift-threshold", a->model_options.dictionary.sift_threshold,
                "New SIFT word beyond this L2 distance (unit descriptors) from every word")->capture_default_str();
  c->add_option("--hue-threshold", a->model_options.dictionary.hue_threshold,
                "New hue word beyond this chi-square distance")->capture_default_str();
  c->add_option("--grey-threshold", a->model_options.dictionary.grey_threshold,
                "New grey-level word beyond this chi-square distance")->capture_default_str();
  c->add_option("--sift-features", a->model_options.features.sift_max_features,
                "Strongest SIFT keypoints kept per image (0: all)")->capture_default_str();
  c->add_option("--sift-scale", a->model_options.features.sift_image_scale,
                "SIFT runs on the image resized by this factor, 0.1..1")->capture_default_str();
  c->add_option("--hue-min-saturation", a->model_options.features.hue_min_saturation,
                "A pixel counts for hue from this HSV saturation on, 0..255")->capture_default_str();
  c->add_option("--hue-min-value", a->model_options.features.hue_min_value,
                "... and from this HSV value on, 0..255")->capture_default_str();
  c->add_option("--hue-min-coloured", a->model_options.features.hue_min_coloured,
                "A window gives a hue feature from this share of coloured pixels on, 0..1")->capture_default_str();
  c->add_option("--forest-trees", a->model_options.search.forest_trees,
                "Nearest-word search: 0 exact (vantage-point trees), else this many randomized k-d trees")
      ->capture_default_str();
  c->add_option("--forest-checks", a->model_options.search.checks,
                "Randomized k-d trees: leaf words examined per query at most")->capture_default_str();
  c->add_flag("--force", a->force, "Replace the model folder if it exists");
  SetCallback(c, [c, a]() { RunZonesLearn(c, *a); });
}

void AddZonesEvalCommand(CLI::App* group) {
  auto a = std::make_shared<ZonesEvalArgs>();
  CLI::App* c = group->add_subcommand(
      "eval", "Localize every frame with the model unchanged: results.csv and the confusion matrix (no-decision column)");
  Input(c->add_option("--recording", a->recording, "Test recording (its zone column is the truth)"))->required();
  Input(c->add_option("--model", a->model, "Zone model folder"))->required();
  Output(c->add_option("--out", a->out, "results.csv: frame,truth,predicted,quality,images_used"))->required();
  Output(c->add_option("--matrix", a->matrix, "Also write the confusion matrix as CSV here"));
  c->add_option("--every", a->eval.every, "Localize every this many frames")->capture_default_str();
  AddVotingOptions(c, &a->eval.voting);
  SetCallback(c, [a]() { RunZonesEval(*a); });
}

}  // namespace

void AddZonesCommand(CLI::App& app) {
  CLI::App* group = app.add_subcommand(
      "zones",
      "Which zone of the garden is the robot in? Bag-of-words zone recognition learned from the user's corrections\n"
      "(ICRA 2007): learn, eval.");
  group->require_subcommand(1);
  AddZonesLearnCommand(group);
  AddZonesEvalCommand(group);
}

}  // namespace slowmark::cli
