// Zone recognition over a recording: interactive learning (ICRA 2007 §IV-B) and evaluation
// (§V, Table I).
//
// A localization at frame k uses the images of frames k, k + step, k + 2 step, ... (at most
// VotingOptions::max_images, fewer at the recording's end): a mower's camera cannot turn, so its
// further views come from driving on (docs/zones.md, "next frames").
//
// Learning (LearnZones): a localization starts at every `every`-th frame (frames 0, every,
// 2 every, ... of the recording, in order); the answerer sees the guess and says whether it is
// right or names the right zone. Only a wrong or missing decision is learned: every feature of
// the images that localization used is labelled with the zone the answerer named. A right guess
// changes nothing. Answerers: OracleAnswerer takes the recording's zone column (an oracle user);
// StreamAnswerer asks on a terminal or reads piped answers, one line per question.
//
// Evaluation (EvaluateZones): every frame (or every `every`-th) is localized with the model
// unchanged; rows frame,truth,predicted,quality,images_used; ConfusionMatrix counts them with a
// no-decision column. Features of a frame are computed once and kept while later
// localizations still need them; evaluation also keeps their words (the model does not change).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "core/recording.h"
#include "localize/zones/zone_model.h"

namespace slowmark::zones {

struct ZoneQuestion {
  long frame = 0;             // the frame the localization started at
  std::string image;          // its image path
  std::string guess;          // the decided zone, "" when there is no decision
  double quality = 0;         // second-level quality
  int images_used = 0;
};

struct ZoneAnswer {
  enum class Kind { kConfirm, kZone, kSkip } kind = Kind::kSkip;
  std::string zone;           // kZone: the right zone
};

class ZoneAnswerer {
 public:
  virtual ~ZoneAnswerer() = default;
  // `known` are the zone names an answer may use.
  virtual ZoneAnswer Ask(const ZoneQuestion& question, const std::vector<std::string>& known) = 0;
};

// Answers from the recording's zone column: confirm when the guess is the frame's zone, else the
// frame's zone; skip frames without a zone label.
class OracleAnswerer : public ZoneAnswerer {
 public:
  explicit OracleAnswerer(const Recording& recording);  // Error when it has no zone column
  ZoneAnswer Ask(const ZoneQuestion& question, const std::vector<std::string>& known) override;

 private:
  const Recording& recording_;
};

// Asks on `prompt` (the frame, its image, the guess) and reads one line per question from `in`:
//   y        the guess is right (only when there is a guess)
//   <zone>   the right zone's name, one of `known` (the guess's own name also confirms it)
//   -        skip this frame
// Leading and trailing blanks are ignored. With retry_on_error (a terminal), a bad answer is
// reported on `prompt` and asked again; otherwise (piped answers) it throws Error naming
// `source`, the line and the field 'answer': an unknown zone, an empty answer, "y" without a
// guess, or the end of input.
class StreamAnswerer : public ZoneAnswerer {
 public:
  StreamAnswerer(std::istream& in, std::ostream& prompt, std::string source, bool retry_on_error);
  ZoneAnswer Ask(const ZoneQuestion& question, const std::vector<std::string>& known) override;

 private:
  ZoneAnswer Parse(const std::string& line, const ZoneQuestion& question, const std::vector<std::string>& known) const;

  std::istream& in_;
  std::ostream& prompt_;
  std::string source_;
  bool retry_;
  long line_ = 0;
};

struct LearnOptions {
  VotingOptions voting;
  int every = 10;                        // a localization starts at every this many frames, 1..100000
  std::vector<std::string> extra_zones;  // zone names an answer may use besides the model's and the recording's
  bool progress = true;                  // show a progress bar (off while asking on a terminal)
  void Check() const;
};

struct LearnReport {
  int questions = 0;     // localizations shown to the answerer
  int confirmed = 0;     // right guesses ("y")
  int corrected = 0;     // wrong guesses, with the right zone given
  int undecided = 0;     // no decision, with the zone given
  int skipped = 0;       // no answer (no zone label, or "-")
  long images_learned = 0;
  long new_words = 0;
  // The answers that named a zone, corrected + undecided: the labels the user had to give
  // (the paper's "number of labels given by the user").
  int answers() const { return corrected + undecided; }
};

LearnReport LearnZones(const Recording& recording, ZoneModel* model, ZoneAnswerer* answerer,
                       const LearnOptions& options);

struct EvaluateOptions {
  VotingOptions voting;
  int every = 1;          // localize every this many frames, 1..100000
  bool progress = true;
  void Check() const;
};

struct ZoneResult {
  long frame = 0;
  std::string truth;      // the recording's zone ("" without a label)
  std::string predicted;  // "" when there is no decision
  double quality = 0;
  int images_used = 0;
};

std::vector<ZoneResult> EvaluateZones(const Recording& recording, const ZoneModel& model,
                                      const EvaluateOptions& options);
// frame,truth,predicted,quality,images_used
std::string ZoneResultsCsv(const std::vector<ZoneResult>& results);

// Rows: the true zones (the model's, then any others of the results, in order of appearance);
// columns: the model's zones, then "no decision". Frames without a truth label are left out.
struct ConfusionMatrix {
  std::vector<std::string> rows, columns;  // columns exclude "no decision"
  std::vector<std::vector<long>> counts;   // [row][column], the last column is no decision
  long Total() const;
  long Correct() const;     // predicted == truth
  long Undecided() const;
  long Wrong() const { return Total() - Correct() - Undecided(); }
};
ConfusionMatrix ZoneConfusion(const std::vector<ZoneResult>& results, const std::vector<std::string>& model_zones);
// An aligned text table like the paper's Table I, with the correct / wrong / no-decision shares.
std::string ConfusionText(const ConfusionMatrix& matrix);
// truth,<zone>...,no decision
std::string ConfusionCsv(const ConfusionMatrix& matrix);

}  // namespace slowmark::zones
