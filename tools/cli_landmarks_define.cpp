// slowmark landmarks define: a landmark set once, relative to an anchor (ICIAP 2022 §3.1:
// (a) a box drawn in one or more frames or dragged with --pick, (b) --auto, (c) a named offset;
// and --random regions for the scaling experiment), with its verdict (landmarks/landmark_check.h).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "anchors/anchors_csv.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/recording.h"
#include "landmarks/define.h"
#include "landmarks/landmark_check.h"
#include "localize/pipeline.h"
#include "localize/quick_validation.h"
#include "tools/cli_common.h"
#include "tools/landmark_pick.h"

namespace slowmark::cli {
namespace {

Box ParseBox(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    try {
      size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError("--box: '" + text + "' is not x,y,w,h (pixels)");
    }
  }
  if (v.size() != 4) throw UsageError("--box: '" + text + "' is not x,y,w,h (pixels)");
  return {v[0], v[1], v[2], v[3]};
}

struct DefineArgs {
  std::string recording, anchors, out, offset, name;
  std::vector<std::string> boxes;
  int anchor = -1, id = -1, random = 0, validate = 0;
  std::vector<long> frames;
  double size = 1.0;
  std::uint64_t seed = 1;
  bool auto_mode = false, append = false, box_units = false, force = false, pick = false;
};

void CheckDefineModes(const DefineArgs& a) {
  const int modes =
      int(!a.boxes.empty()) + int(!a.offset.empty()) + int(a.random > 0) + int(a.auto_mode) + int(a.pick);
  if (modes != 1)
    throw UsageError("landmarks define: give exactly one of --box (with --frame), --pick, --offset, --random, --auto");
  if (a.boxes.size() != a.frames.size())
    throw UsageError("landmarks define: " + std::to_string(a.boxes.size()) + " --box but " +
                     std::to_string(a.frames.size()) + " --frame: give one --frame F per --box, in the same order");
}

// --pick: the box dragged in the frame where the tag is seen largest, as --frame F --box B.
DrawnBox PickDrawnBox(const DefineArgs& a, const Recording& recording, const std::vector<AnchorRow>& anchors) {
  const long frame = LargestAnchorFrame(anchors, a.anchor);
  Box anchor_box;
  for (const AnchorRow& r : anchors)
    if (r.id == a.anchor && r.frame == frame) anchor_box = r.box;
  const std::string fallback = "slowmark landmarks define --recording " + a.recording + " --anchors " + a.anchors +
                               " --anchor " + std::to_string(a.anchor) + " --frame " + std::to_string(frame) +
                               " --box X,Y,W,H --out " + a.out + (a.append ? " --append" : "");
  const Box box = PickBox(recording, frame, anchor_box, fallback);
  std::cout << "picked frame " << frame << " box " << FormatFixed(box.x, 1) << "," << FormatFixed(box.y, 1) << ","
            << FormatFixed(box.w, 1) << "," << FormatFixed(box.h, 1) << "\n";
  return {frame, box};
}

// Mode (a): one landmark from the drawn boxes (their medians), with warnings for a box on the
// image's edge and for boxes that disagree.
LandmarkSpec DefineFromDrawn(const DefineContext& c, const std::vector<DrawnBox>& drawn, std::string* note) {
  for (const DrawnBox& d : drawn)
    if (d.box.y < 1 || d.box.y + d.box.h > c.recording->info.camera.height - 1)
      std::cerr << "warning: the box in frame " << d.frame << " touches the image's top or bottom edge: if the "
                << "image cuts the landmark there, its offset and size come out wrong; draw it where it is in full view\n";
  LandmarkSpec spec = DefineFromBoxes(c, drawn);
  if (drawn.size() > 1) {
    *note = " (medians of " + std::to_string(drawn.size()) + " boxes)";
    const double offset_spread = spec.defined["offset_spread"], size_spread = spec.defined["size_spread"];
    if (offset_spread > 0.5 || size_spread > 1.3)
      std::cerr << "warning: the boxes disagree (a centre " << offset_spread << " anchor boxes from the median, a size "
                << size_spread << "x off it): check that each box is drawn on the same region\n";
  }
  return spec;
}

bool HasTruth(const Recording& r) {
  return std::all_of(r.frames.begin(), r.frames.end(), [](const FrameRecord& f) { return bool(f.truth); });
}

// --auto's last step (issue 22, "A good landmark is easy to get"): of the candidates whose
// region check is ok, the one whose quick SFA validation (localize/quick_validation.h) is
// best relative to always answering the mean position. Needs the recording's truth poses.
void ValidateAutoChoice(const DefineContext& c, AutoChoice* choice, std::string* note) {
  std::vector<const AutoCandidate*> ok;
  for (const AutoCandidate& k : choice->checked)
    if (k.ok) ok.push_back(&k);
  if (ok.size() < 2) return;  // nothing to rank
  if (!HasTruth(*c.recording)) {
    std::cerr << "note: --auto: " << c.recording->dir.string()
              << " has no truth poses, so its candidates are ranked by distinctiveness alone\n";
    return;
  }
  const AutoCandidate* best = nullptr;
  QuickValidation best_v;
  for (size_t k = 0; k < ok.size(); ++k) {
    const LandmarkSpec& s = ok[k]->spec;
    std::cerr << "--auto: candidate " << k + 1 << " of " << ok.size() << " (offset " << s.offset_x << ", "
              << s.offset_y << ", side " << s.width << " anchor boxes, distinctiveness " << ok[k]->score << "): ";
    try {
      LandmarkSpec labelled = s;
      labelled.id = std::max(0, s.id);
      const QuickValidation v = QuickValidate(*c.recording, *c.anchors, labelled, QuickValidationOptions());
      std::cerr << "quick SFA validation median " << v.validation_median_m << " m, " << v.Ratio() << " of the "
                << v.constant_median_m << " m of always answering the mean position (" << v.views << " views)\n";
      if (!best || v.Ratio() < best_v.Ratio()) best = ok[k], best_v = v;
    } catch (const Error& e) {
      std::cerr << e.what() << "\n";
    }
  }
  if (!best) return;
  const double weak_ratio = MapOptions().max_weak_ratio;
  if (best_v.Ratio() > weak_ratio)
    std::cerr << "warning: --auto: even the best candidate's quick SFA validation is " << best_v.Ratio()
              << " of always answering the mean position (map calls a landmark weak above " << weak_ratio
              << "): no region around anchor " << c.anchor
              << " tells places apart in this recording; draw a box around a whole object (--pick), or drive the "
                 "mapping run where the anchor is seen from more places\n";
  choice->spec = best->spec;
  choice->score = best->score;
  choice->spec.defined["criterion"] =
      "of the most distinctive candidates (median over frames of 1 - best NCC elsewhere in the row band) whose "
      "region check is ok, the one with the lowest quick SFA validation ratio";
  choice->spec.defined["quick_validation"] = {{"validation_median_m", best_v.validation_median_m},
                                              {"constant_median_m", best_v.constant_median_m},
                                              {"ratio", best_v.Ratio()},
                                              {"views", best_v.views},
                                              {"candidates", int(ok.size())}};
  *note = " (distinctiveness " + std::to_string(best->score) + ", quick SFA validation ratio " +
          std::to_string(best_v.Ratio()) + ", best of " + std::to_string(ok.size()) + " ok candidates)";
}

// The landmarks of the one mode given; `note` says how they were found, for the summary.
std::vector<LandmarkSpec> DefineNew(const DefineArgs& a, const DefineContext& c, const std::vector<AnchorRow>& anchors,
                                    std::string* note) {
  std::vector<DrawnBox> drawn;
  for (size_t i = 0; i < a.boxes.size(); ++i) drawn.push_back({a.frames[i], ParseBox(a.boxes[i])});
  if (a.pick) drawn.push_back(PickDrawnBox(a, *c.recording, anchors));
  if (!drawn.empty()) return {DefineFromDrawn(c, drawn, note)};
  if (!a.offset.empty()) return {DefineFromOffset(c, a.offset, a.size)};
  if (a.random > 0) {
    RandomRegionOptions o;
    o.count = a.random;
    o.random_seed = a.seed;
    return DefineRandom(c, o);
  }
  AutoRegionOptions ao;
  ao.ok_candidates = std::max(1, std::min(a.validate, ao.checked_candidates));
  AutoChoice choice = DefineAuto(c, ao);
  *note = " (distinctiveness " + std::to_string(choice.score) + " best of " + std::to_string(choice.candidates) +
          " candidates)";
  if (a.validate > 0) ValidateAutoChoice(c, &choice, note);
  return {choice.spec};
}

// The region's verdict (landmarks/landmark_check.h) of each spec from `first` on, stored with it;
// an unusable region is refused unless --force (random regions, the scaling experiment's, are kept).
void CheckNewRegions(const DefineArgs& a, const Recording& recording, const std::vector<AnchorRow>& anchors,
                     size_t first, std::vector<LandmarkSpec>* all) {
  std::vector<std::string> refused;
  for (size_t k = first; k < all->size(); ++k) {
    LandmarkSpec& s = (*all)[k];
    const LandmarkCheck check = CheckLandmarkRegion(recording, anchors, s);
    s.defined["check"] = check.ToJson();
    std::cout << check.verdict.Line("define", s.id, s.name) << "\n";
    if (check.verdict.level == Verdict::Level::kUnusable && a.random == 0 && !a.force) refused.push_back("'" + s.name + "'");
  }
  if (!refused.empty())
    throw Error("landmarks define: " + refused.front() + " is unusable as a landmark (above); nothing was written to " +
                a.out + " (--force writes it anyway)");
}

void RunDefine(const DefineArgs& a) {
  CheckDefineModes(a);
  const Recording recording = ReadRecording(a.recording);
  const std::vector<AnchorRow> anchors = ReadAnchors(a.anchors);
  const DefineContext c{&recording, &anchors, a.anchor, a.id, a.name, !a.box_units};
  std::string note;
  const std::vector<LandmarkSpec> added = DefineNew(a, c, anchors, &note);
  std::vector<LandmarkSpec> existing;
  if (a.append && std::filesystem::exists(a.out)) existing = ReadLandmarks(a.out);
  std::vector<LandmarkSpec> all = AppendSpecs(existing, added);
  CheckNewRegions(a, recording, anchors, existing.size(), &all);
  WriteLandmarks(a.out, all);
  for (size_t k = existing.size(); k < all.size(); ++k) {
    const LandmarkSpec& s = all[k];
    std::cout << "landmark " << s.id << " '" << s.name << "': anchor " << s.anchor << ", offset " << s.offset_x << ", "
              << s.offset_y << ", size " << s.width << " x " << s.height
              << (s.geometry == "wall" ? " tag sides on the tag's wall (" : " anchor boxes (") << s.mode << ")" << note
              << "\n";
  }
  Wrote() << "wrote " << a.out << ": " << all.size() << " landmarks\n";
}

}  // namespace

void AddLandmarksDefineCommand(CLI::App* group) {
  auto d = std::make_shared<DefineArgs>();
  CLI::App* define = group->add_subcommand(
      "define",
      "Set a landmark relative to an anchor, once: (a) --frame F --box x,y,w,h; (c) --offset\n"
      "above|below|left|right [--size S]; --random N --seed S; (b) --auto (most distinctive region).");
  Input(define->add_option("--recording", d->recording, "Recording folder"))->required();
  Input(define->add_option("--anchors", d->anchors, "anchors.csv (slowmark anchors)"))->required();
  define->add_option("--anchor", d->anchor, "Anchor id")->required()->check(CLI::NonNegativeNumber);
  Output(define->add_option("--out", d->out, "landmarks.json to write"))->required();
  define->add_option("--frame", d->frames, "(a) frame id where --box is drawn (repeat with --box for several frames)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  define->add_option("--box", d->boxes,
                     "(a) landmark box in that frame: x,y,w,h pixels. Boxes drawn in several frames (--frame F1 --box B1\n"
                     "--frame F2 --box B2 ...) give the medians of their offsets and sizes: steadier labels than one view")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  define->add_option("--offset", d->offset, "(c) named fixed offset")->check(CLI::IsMember({"above", "below", "left", "right"}));
  define->add_option("--size", d->size, "(c) region side, anchor-box units")->capture_default_str();
  define->add_option("--random", d->random, "N random regions around the anchor")->check(CLI::PositiveNumber);
  define->add_option("--seed", d->seed, "Random seed for --random")->capture_default_str();
  define->add_flag("--auto", d->auto_mode, "(b) the most distinctive region around the anchor whose region check is ok");
  define->add_option("--validate", d->validate,
                     "(b) with --auto: compare this many ok candidates by a quick SFA validation (one network on each "
                     "one's labelled views; needs truth poses) and keep the best; 0: the most distinctive ok one. "
                     "Not the default: on a development seed it chose worse regions (docs/landmarks.md)")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  define->add_flag("--pick", d->pick,
                   "(a) drag the landmark's box in a window showing the frame where the tag is seen largest "
                   "(needs a display; writes what --frame F --box x,y,w,h writes)");
  define->add_option("--id", d->id, "Landmark id (default: the next free one)");
  define->add_option("--name", d->name, "Landmark name");
  define->add_flag("--append", d->append, "Add to an existing landmarks.json");
  define->add_flag("--force", d->force,
                   "Replace an existing --out, and write a region even when its check (distinctiveness, share of "
                   "frames in the image, parallax) finds it unusable");
  define->add_flag("--box-units", d->box_units,
                   "(a) measure the drawn boxes in anchor-box units (the paper's fixed 2D offset) even where the\n"
                   "tag's corners are known (default: on the tag's wall, which stays right in close oblique views)");
  SetCallback(define, [d]() { RunDefine(*d); });
}

}  // namespace slowmark::cli
