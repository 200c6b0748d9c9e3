#include "localize/zones/voting.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark::zones {
namespace {

TEST(CountVotes, QualityFormula) {
  const long votes[] = {2, 7, 1};
  const VoteCount c = CountVotes(votes, 3);
  EXPECT_EQ(c.winner, 1);
  EXPECT_EQ(c.winner_votes, 7);
  EXPECT_EQ(c.second_votes, 2);
  EXPECT_EQ(c.total, 10);
  EXPECT_DOUBLE_EQ(c.quality, (7.0 - 2.0) / 10.0);
  const long tie[] = {4, 4, 2};
  EXPECT_DOUBLE_EQ(CountVotes(tie, 3).quality, 0.0);
  EXPECT_EQ(CountVotes(tie, 3).winner, 0);
  const long none[] = {0, 0};
  EXPECT_EQ(CountVotes(none, 2).winner, -1);
  EXPECT_DOUBLE_EQ(CountVotes(none, 2).quality, 0.0);
  const long alone[] = {0, 3};
  EXPECT_DOUBLE_EQ(CountVotes(alone, 2).quality, 1.0);
}

// A 1-d dictionary whose word i sits at i (threshold 0.1: features at i are word i).
struct Fixture {
  Dictionary dictionary{1, Metric::kL2, 0.1};
  int Word(float at, std::initializer_list<int> zones) {
    const int w = dictionary.FindOrAdd(&at);
    for (int z : zones) dictionary.MarkSeen(w, z);
    return w;
  }
};

TEST(VoteWords, WordsSeenInEveryZoneDoNotVote) {
  Fixture f;
  const int everywhere = f.Word(0, {0, 1, 2});
  const int in0 = f.Word(1, {0});
  const int in01 = f.Word(2, {0, 1});
  VotingOptions o;
  o.min_words = 0;
  VoteScratch scratch;
  // Ten "everywhere" words and one informative word: only the latter votes.
  std::vector<int> words(10, everywhere);
  words.push_back(in0);
  words.push_back(-1);  // unknown feature
  FirstLevelVote v = VoteWords(f.dictionary, words, 3, o, &scratch);
  EXPECT_EQ(v.voting_words, 1);
  EXPECT_EQ(v.count.total, 1);
  EXPECT_EQ(v.count.winner, 0);
  // A word seen in zones 0 and 1 votes for both.
  v = VoteWords(f.dictionary, {in01}, 3, o, &scratch);
  EXPECT_EQ(v.count.total, 2);
  EXPECT_DOUBLE_EQ(v.count.quality, 0.0);
  EXPECT_FALSE(v.passes);  // a tie never passes a quality threshold of 0.1
  // With two zones in the model, in01 is seen everywhere and does not vote.
  v = VoteWords(f.dictionary, {in01, in01}, 2, o, &scratch);
  EXPECT_EQ(v.voting_words, 0);
  EXPECT_FALSE(v.passes);
}

TEST(VoteWords, ThresholdsOnQualityAndWordCount) {
  Fixture f;
  const int a = f.Word(0, {0}), b = f.Word(1, {1});
  VotingOptions o;
  o.first_level_quality = 0.5;
  o.min_words = 4;
  VoteScratch scratch;
  // 3 words for zone 0, 1 for zone 1: quality 0.5, 4 words: passes.
  EXPECT_TRUE(VoteWords(f.dictionary, {a, a, a, b}, 2, o, &scratch).passes);
  // 3 words: too few.
  EXPECT_FALSE(VoteWords(f.dictionary, {a, a, a}, 2, o, &scratch).passes);
  // 3 to 2: quality 0.2 < 0.5.
  EXPECT_FALSE(VoteWords(f.dictionary, {a, a, a, b, b}, 2, o, &scratch).passes);
}

TEST(DecideZone, StopsAtTheDecisionQualityOrGivesNoDecision) {
  Fixture f;
  const int a = f.Word(0, {0}), b = f.Word(1, {1});
  VotingOptions o;
  o.min_words = 1;
  o.max_images = 3;
  VoteScratch scratch;
  // Two spaces sharing one dictionary, so that one image can cast two second-level votes.
  const std::array<const Dictionary*, kSpaceCount> two = {&f.dictionary, &f.dictionary, nullptr};
  ImageWords split, both_a, only_b;
  split.words[0] = {a, a};
  split.words[1] = {b, b};   // second level 1 : 1 per image, quality 0
  both_a.words[0] = both_a.words[1] = {a, a};
  only_b.words[0] = {b, b};  // space 1 has no words: one vote
  // An image whose spaces agree decides at once: 2 : 0, quality 1.
  ZoneDecision d = DecideZone(two, 2, {&both_a, &split}, o, &scratch);
  EXPECT_EQ(d.zone, 0);
  EXPECT_EQ(d.images_used, 1);
  EXPECT_EQ(d.second_level_votes, 2);
  // Disagreeing spaces: 1 : 1 after the first image, then 3 : 1 = quality 0.5 decides zone 0.
  d = DecideZone(two, 2, {&split, &both_a}, o, &scratch);
  EXPECT_EQ(d.zone, 0);
  EXPECT_EQ(d.images_used, 2);
  EXPECT_DOUBLE_EQ(d.quality, 0.5);
  // Always disagreeing: no decision after max_images (3), even with more images given.
  d = DecideZone(two, 2, {&split, &split, &split, &both_a}, o, &scratch);
  EXPECT_EQ(d.zone, -1);
  EXPECT_EQ(d.images_used, 3);
  EXPECT_DOUBLE_EQ(d.quality, 0.0);
  // 1 : 1, then 1 : 2 = quality 1/3 < 0.5, then (split) 2 : 3 = 0.2: no decision.
  d = DecideZone(two, 2, {&split, &only_b, &split}, o, &scratch);
  EXPECT_EQ(d.zone, -1);
  EXPECT_NEAR(d.quality, 0.2, 1e-12);
  // Fewer images than max_images (the recording's end): no decision after those.
  ImageWords empty;
  d = DecideZone(two, 2, {&empty, &empty}, o, &scratch);
  EXPECT_EQ(d.zone, -1);
  EXPECT_EQ(d.images_used, 2);
  EXPECT_EQ(d.second_level_votes, 0);
}

// max_zone_share: a word seen in more than that share of the zones is silent; at 1 (the
// default, the paper) only words seen in every zone are.
TEST(VoteWords, WordsSeenNearlyEverywhereAreSilentBelowShareOne) {
  Fixture f;
  const int in012 = f.Word(0, {0, 1, 2});  // 3 of 5 zones
  const int in01 = f.Word(1, {0, 1});      // 2 of 5
  const int in3 = f.Word(2, {3});          // 1 of 5
  VotingOptions o;
  o.min_words = 0;
  VoteScratch scratch;
  const std::vector<int> words = {in012, in012, in01, in3};
  FirstLevelVote v = VoteWords(f.dictionary, words, 5, o, &scratch);
  EXPECT_EQ(v.voting_words, 4);
  EXPECT_EQ(v.count.total, 3 + 3 + 2 + 1);
  EXPECT_EQ(v.count.winner, 0);  // zones 0 and 1 tie at 3, the lower id
  o.max_zone_share = 0.5;          // at most 2.5 of 5 zones: in012 is silent
  v = VoteWords(f.dictionary, words, 5, o, &scratch);
  EXPECT_EQ(v.voting_words, 2);
  EXPECT_EQ(v.count.total, 2 + 1);
  EXPECT_DOUBLE_EQ(v.count.quality, 0.0);  // zones 0 and 1 tie at 1, zone 3 has 1
  o.max_zone_share = 0.2;                  // only words of one zone vote
  v = VoteWords(f.dictionary, words, 5, o, &scratch);
  EXPECT_EQ(v.voting_words, 1);
  EXPECT_EQ(v.count.winner, 3);
  EXPECT_DOUBLE_EQ(v.count.quality, 1.0);
}

TEST(VotingOptions, DefaultsPassCheckAndBadValuesAreRefused) {
  VotingOptions o;
  EXPECT_NO_THROW(o.Check());
  o.decision_quality = 0;
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.max_images = 0;
  EXPECT_THROW(o.Check(), UsageError);
  o = {};
  o.max_zone_share = 0;
  EXPECT_THROW(o.Check(), UsageError);
  o.max_zone_share = 1.5;
  EXPECT_THROW(o.Check(), UsageError);
}

}  // namespace
}  // namespace slowmark::zones
