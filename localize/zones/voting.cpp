#include "localize/zones/voting.h"

#include <algorithm>
#include <cstdint>

#include "core/error.h"
#include "core/options.h"

namespace slowmark::zones {

void VotingOptions::Check() const {
  const char* o = "VotingOptions";
  CheckOption(first_level_quality >= 0 && first_level_quality <= 1, o, "first_level_quality", "must be in [0, 1]",
              first_level_quality);
  CheckOption(min_words >= 0, o, "min_words", "must be >= 0", min_words);
  CheckOption(decision_quality > 0 && decision_quality <= 1, o, "decision_quality", "must be in (0, 1]",
              decision_quality);
  CheckOption(max_images >= 1 && max_images <= 1000, o, "max_images", "must be in 1..1000", max_images);
  CheckOption(frame_step >= 1 && frame_step <= 1000, o, "frame_step", "must be in 1..1000", frame_step);
  CheckOption(max_zone_share > 0 && max_zone_share <= 1, o, "max_zone_share", "must be in (0, 1]", max_zone_share);
}

VoteCount CountVotes(const long* votes, int zones) {
  VoteCount c;
  for (int z = 0; z < zones; ++z) {
    c.total += votes[z];
    if (votes[z] > c.winner_votes) {
      c.second_votes = c.winner_votes;
      c.winner_votes = votes[z];
      c.winner = z;
    } else if (votes[z] > c.second_votes) {
      c.second_votes = votes[z];
    }
  }
  if (c.total > 0) c.quality = double(c.winner_votes - c.second_votes) / double(c.total);
  return c;
}

FirstLevelVote VoteWords(const Dictionary& dictionary, const std::vector<int>& words, int zones,
                         const VotingOptions& options, VoteScratch* scratch) {
  std::vector<long>& votes = scratch->first;
  votes.assign(size_t(zones), 0);  // no allocation once the capacity is there
  FirstLevelVote vote;
  const double most = options.max_zone_share * zones;  // zones a voting word may have been seen in, at most
  for (const int w : words) {
    if (w < 0) continue;                                // unknown feature
    const int seen = dictionary.ZoneCount(w);
    if (seen == 0 || seen >= zones) continue;           // seen in every zone: no information
    if (seen > most) continue;                          // seen nearly everywhere
    const std::uint64_t* set = dictionary.zone_sets().data() + size_t(w) * kZoneBlocks;
    for (int b = 0; b * 64 < zones; ++b)
      for (std::uint64_t bits = set[b]; bits; bits &= bits - 1) ++votes[size_t(b * 64 + __builtin_ctzll(bits))];
    ++vote.voting_words;
  }
  vote.count = CountVotes(votes.data(), zones);
  vote.passes = vote.count.winner >= 0 && vote.count.quality >= options.first_level_quality &&
                vote.voting_words >= options.min_words;
  return vote;
}

TwoStageVote::TwoStageVote(const std::array<const Dictionary*, kSpaceCount>& dictionaries, int zones,
                           const VotingOptions& options, VoteScratch* scratch)
    : dictionaries_(dictionaries), zones_(zones), options_(options), scratch_(scratch) {
  scratch_->second.assign(size_t(std::max(zones, 0)), 0);
}

bool TwoStageVote::Add(const ImageWords& image) {
  SLOWMARK_CHECK(!done()) << "TwoStageVote::Add after the vote is done";
  std::vector<long>& second = scratch_->second;
  for (int s = 0; s < kSpaceCount; ++s) {
    if (!dictionaries_[size_t(s)]) continue;
    const FirstLevelVote vote = VoteWords(*dictionaries_[size_t(s)], image.words[size_t(s)], zones_, options_, scratch_);
    if (!vote.passes) continue;
    ++second[size_t(vote.count.winner)];
    ++decision_.second_level_votes;
  }
  ++decision_.images_used;
  const VoteCount c = CountVotes(second.data(), zones_);
  decision_.quality = c.quality;
  if (c.winner >= 0 && c.quality >= options_.decision_quality) decision_.zone = c.winner;
  return done();
}

ZoneDecision DecideZone(const std::array<const Dictionary*, kSpaceCount>& dictionaries, int zones,
                        const std::vector<const ImageWords*>& images, const VotingOptions& options,
                        VoteScratch* scratch) {
  TwoStageVote vote(dictionaries, zones, options, scratch);
  for (const ImageWords* image : images)
    if (vote.Add(*image)) break;
  return vote.decision();
}

}  // namespace slowmark::zones
