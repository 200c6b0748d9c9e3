// Two-stage voting (ICRA 2007 §IV-A, Fig. 2).
//
// First level, per image and feature space: every recognized word votes once for each zone it
// has been seen in; unknown features and words seen in every zone of the model do not vote
// (they carry no information), nor, when max_zone_share < 1, words seen in more than that share
// of the zones (nearly everywhere: they add to every zone's count and so dilute the quality). The vote's quality is
//     quality = (n_winner − n_second) / Σ_i n_i
// (0 when nobody voted; a tie for the first place has quality 0). The winner votes once at the
// second level when quality >= first_level_quality and the number of voting words >= min_words.
//
// Second level: after each image (all its feature spaces), the same quality over the
// second-level votes; the zone is decided as soon as it reaches decision_quality. When
// max_images images have been used without that, there is no decision. (The paper checks
// "until the quality of the second level vote reaches a given threshold"; checking after every
// image rather than after every space keeps one space's lone first vote, quality 1, from
// deciding before the other spaces of the same image have voted.)
//
// The images of one localization are the frame and the frames after it in the recording
// (frame k, k + frame_step, ...): a mower's camera cannot turn its head as the paper's Aibo did,
// so it takes its further views by driving on (see docs/zones.md).
#pragma once

#include <array>
#include <vector>

#include "localize/zones/dictionary.h"
#include "localize/zones/zone_features.h"

namespace slowmark::zones {

struct VotingOptions {
  double first_level_quality = 0.1;  // paper §V: a first-level winner votes when its quality >= this, [0, 1]
  int min_words = 5;                 // paper §V: ... and at least this many words voted, >= 0
  double decision_quality = 0.5;     // paper §IV-A: second-level quality that decides, (0, 1]
  int max_images = 10;               // paper §IV-A: images per localization at most, 1..1000
  int frame_step = 1;                // the further images are frames k + step, k + 2 step, ..., 1..1000
  double max_zone_share = 1;         // a word seen in more than this share of the zones does not vote, (0, 1]
                                     // (1: the paper's rule, only words seen in every zone are silent)
  void Check() const;
};

struct VoteCount {
  int winner = -1;         // zone with the most votes (the lower id on a tie), -1: no vote
  long winner_votes = 0;
  long second_votes = 0;   // the runner-up's votes
  long total = 0;          // Σ n_i
  double quality = 0;      // (winner_votes − second_votes) / total, 0 when total = 0
};

// Counts votes[0 .. zones).
VoteCount CountVotes(const long* votes, int zones);

// The word of every feature of one image, per space (-1: unknown feature).
struct ImageWords {
  std::array<std::vector<int>, kSpaceCount> words;
};

struct FirstLevelVote {
  VoteCount count;
  int voting_words = 0;   // words that voted (known, and not seen in every zone)
  bool passes = false;    // the winner votes at the second level
};

// Reusable buffers of a localization (no allocation once sized).
struct VoteScratch {
  std::vector<long> first, second;
};

// The first-level vote of one image's words in one space, for a model of `zones` zones.
FirstLevelVote VoteWords(const Dictionary& dictionary, const std::vector<int>& words, int zones,
                         const VotingOptions& options, VoteScratch* scratch);

struct ZoneDecision {
  int zone = -1;           // the decided zone, -1: no decision
  double quality = 0;      // second-level quality when it stopped
  int images_used = 0;     // images looked at (1..max_images, fewer at the recording's end)
  int second_level_votes = 0;
};

// The second level, one image at a time (a caller computes an image's words only when the
// vote still needs them). `dictionaries` are indexed by Space (nullptr: the space is not used);
// everything given must outlive the vote.
class TwoStageVote {
 public:
  TwoStageVote(const std::array<const Dictionary*, kSpaceCount>& dictionaries, int zones,
               const VotingOptions& options, VoteScratch* scratch);
  // Votes with the next image; returns done().
  bool Add(const ImageWords& image);
  // Decided, or max_images used.
  bool done() const { return decision_.zone >= 0 || decision_.images_used >= options_.max_images; }
  const ZoneDecision& decision() const { return decision_; }

 private:
  std::array<const Dictionary*, kSpaceCount> dictionaries_;
  int zones_;
  const VotingOptions& options_;
  VoteScratch* scratch_;
  ZoneDecision decision_;
};

// Two-stage voting over `images` (in order; at most options.max_images are used) with one
// dictionary per space (indexed by Space).
ZoneDecision DecideZone(const std::array<const Dictionary*, kSpaceCount>& dictionaries, int zones,
                        const std::vector<const ImageWords*>& images, const VotingOptions& options,
                        VoteScratch* scratch);

}  // namespace slowmark::zones
