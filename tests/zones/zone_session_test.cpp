#include "localize/zones/zone_session.h"

#include <gtest/gtest.h>

#include <sstream>

#include "core/error.h"
#include "tests/core/test_dir.h"
#include "tests/zones/zone_test_util.h"

namespace slowmark::zones {
namespace {

const std::vector<std::string> kZones = {"front lawn", "orchard", "patio"};

// Wraps an answerer and records every question.
class Logging : public ZoneAnswerer {
 public:
  explicit Logging(ZoneAnswerer* inner) : inner_(inner) {}
  ZoneAnswer Ask(const ZoneQuestion& q, const std::vector<std::string>& known) override {
    questions.push_back(q);
    return inner_->Ask(q, known);
  }
  std::vector<ZoneQuestion> questions;

 private:
  ZoneAnswerer* inner_;
};

class ZoneSessionTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    testing::WriteZoneRecording(root_ / "rec", kZones, 6);
    rec_ = ReadRecording(root_ / "rec");
    options_.every = 2;
    options_.voting.max_images = 3;
    options_.progress = false;
  }
  Recording rec_;
  LearnOptions options_;
};

TEST_F(ZoneSessionTest, LearnsOnlyFromWrongOrUndecidedLocalizations) {
  ZoneModel model;
  OracleAnswerer oracle(rec_);
  Logging log(&oracle);
  const LearnReport first = LearnZones(rec_, &model, &log, options_);
  EXPECT_EQ(first.questions, 9);
  EXPECT_GT(first.answers(), 0);
  // images_learned counts exactly the images of the wrong or undecided localizations.
  long expected_images = 0;
  for (const ZoneQuestion& q : log.questions) {
    const std::string truth = rec_.frames[size_t(q.frame)].zone;
    if (q.guess != truth) expected_images += q.images_used;
  }
  EXPECT_EQ(first.images_learned, expected_images);
  EXPECT_EQ(first.confirmed + first.answers(), first.questions);

  // A second pass over the same recording: every confirmed localization leaves the model as it was.
  const std::vector<float> words = model.dictionary(Space::kHue).index().words();
  const std::vector<std::uint64_t> zones = model.dictionary(Space::kHue).zone_sets();
  const LearnReport second = LearnZones(rec_, &model, &oracle, options_);
  if (second.answers() == 0) {
    EXPECT_EQ(model.dictionary(Space::kHue).index().words(), words);
    EXPECT_EQ(model.dictionary(Space::kHue).zone_sets(), zones);
    EXPECT_EQ(second.images_learned, 0);
  }
  EXPECT_EQ(second.confirmed, 9 - second.answers());
  EXPECT_LE(second.answers(), first.answers());
}

TEST_F(ZoneSessionTest, ARightGuessIsNeverLearned) {
  // An answerer that confirms everything: nothing is ever learned, even from an empty model.
  class Confirm : public ZoneAnswerer {
   public:
    ZoneAnswer Ask(const ZoneQuestion&, const std::vector<std::string>&) override { return {ZoneAnswer::Kind::kConfirm, ""}; }
  } confirm;
  ZoneModel model;
  const LearnReport r = LearnZones(rec_, &model, &confirm, options_);
  EXPECT_EQ(r.confirmed, 9);
  EXPECT_EQ(model.WordCount(), 0);
  EXPECT_EQ(r.images_learned, 0);
}

TEST_F(ZoneSessionTest, AWrongGuessIsLearnedWithTheGivenZone) {
  ZoneModel model;
  // Teach zone 0's images as "orchard" (wrong), then let the oracle correct.
  ZoneFeatureExtractor extractor(model.options().features);
  ImageFeatures a, b;
  extractor.Extract(rec_.LoadImage(0), &a);
  extractor.Extract(rec_.LoadImage(6), &b);
  model.Learn({&a}, model.AddZone("orchard"));
  model.Learn({&b}, model.AddZone("front lawn"));
  OracleAnswerer oracle(rec_);
  Logging log(&oracle);
  options_.every = 1;
  const LearnReport r = LearnZones(rec_, &model, &log, options_);
  ASSERT_FALSE(log.questions.empty());
  EXPECT_EQ(log.questions[0].guess, "orchard");  // frame 0 looks like what was taught as orchard
  EXPECT_GE(r.corrected, 1);
}

TEST_F(ZoneSessionTest, PipedAnswersGiveTheSameModelAsTheOracle) {
  ZoneModel by_oracle;
  OracleAnswerer oracle(rec_);
  Logging log(&oracle);
  const LearnReport a = LearnZones(rec_, &by_oracle, &log, options_);
  // The same answers typed: the zone's name each time ("y" where the guess was right).
  std::string typed;
  for (const ZoneQuestion& q : log.questions) {
    const std::string truth = rec_.frames[size_t(q.frame)].zone;
    typed += (q.guess == truth ? "y" : "  " + truth + " ") + "\n";
  }
  std::istringstream in(typed);
  std::ostringstream prompt;
  StreamAnswerer stream(in, prompt, "stdin", false);
  ZoneModel by_user;
  const LearnReport b = LearnZones(rec_, &by_user, &stream, options_);
  EXPECT_EQ(a.questions, b.questions);
  EXPECT_EQ(a.answers(), b.answers());
  EXPECT_EQ(by_user.zones(), by_oracle.zones());
  for (const Space s : {Space::kSift, Space::kHue, Space::kGrey}) {
    EXPECT_EQ(by_user.dictionary(s).index().words(), by_oracle.dictionary(s).index().words());
    EXPECT_EQ(by_user.dictionary(s).zone_sets(), by_oracle.dictionary(s).zone_sets());
  }
  EXPECT_NE(prompt.str().find("frame 0 ("), std::string::npos);
}

void ExpectAnswerError(const Recording& rec, const LearnOptions& options, const std::string& typed,
                       const std::string& wanted) {
  std::istringstream in(typed);
  std::ostringstream prompt;
  StreamAnswerer stream(in, prompt, "stdin", false);
  ZoneModel model;
  try {
    LearnZones(rec, &model, &stream, options);
    ADD_FAILURE() << "no error for answers '" << typed << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(wanted), std::string::npos) << e.what();
  }
}

TEST_F(ZoneSessionTest, BadAnswersAreRefusedByLine) {
  ExpectAnswerError(rec_, options_, "frnt lawn\n", "stdin:1: field 'answer': unknown zone 'frnt lawn' for frame 0");
  ExpectAnswerError(rec_, options_, "front lawn\n\n", "stdin:2: field 'answer': empty answer for frame 2");
  ExpectAnswerError(rec_, options_, "y\n", "stdin:1: field 'answer': 'y' for frame 0, which has no guess");
  ExpectAnswerError(rec_, options_, "front lawn\n", "stdin:2: field 'answer': end of input before the answer for frame 2");
  ExpectAnswerError(rec_, options_, "", "stdin:1: field 'answer': end of input");
}

TEST_F(ZoneSessionTest, OnATerminalABadAnswerIsAskedAgain) {
  std::istringstream in("frnt\nfront lawn\n-\n-\n-\n-\n-\n-\n-\n-\n");
  std::ostringstream prompt;
  StreamAnswerer stream(in, prompt, "stdin", true);
  ZoneModel model;
  const LearnReport r = LearnZones(rec_, &model, &stream, options_);
  EXPECT_EQ(r.undecided, 1);
  EXPECT_EQ(r.skipped, 8);
  EXPECT_NE(prompt.str().find("unknown zone 'frnt'"), std::string::npos);
}

TEST_F(ZoneSessionTest, OracleNeedsAZoneColumn) {
  Recording no_zones = rec_;
  no_zones.has_zones = false;
  EXPECT_THROW(OracleAnswerer{no_zones}, Error);
}

TEST_F(ZoneSessionTest, EvaluationRowsAndConfusionMatrix) {
  ZoneModel model;
  OracleAnswerer oracle(rec_);
  options_.every = 1;
  LearnZones(rec_, &model, &oracle, options_);
  EvaluateOptions eo;
  eo.progress = false;
  eo.voting.max_images = 3;
  const std::vector<ZoneResult> results = EvaluateZones(rec_, model, eo);
  ASSERT_EQ(results.size(), rec_.frames.size());
  EXPECT_EQ(results.back().images_used, 1);  // the last frame has no next frames
  const ConfusionMatrix m = ZoneConfusion(results, model.zones());
  EXPECT_EQ(m.Total(), 18);
  EXPECT_EQ(m.columns, model.zones());
  EXPECT_GE(m.Correct(), 12);  // learned on this very recording
  const std::string csv = ZoneResultsCsv(results);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,truth,predicted,quality,images_used");
  EXPECT_NE(ConfusionText(m).find("no decision"), std::string::npos);
  EXPECT_EQ(ConfusionCsv(m).substr(0, 6), "truth,");
}

TEST(ConfusionMatrix, CountsWrongAndUndecided) {
  const std::vector<ZoneResult> results = {{0, "a", "a", 1, 1}, {1, "a", "b", 1, 1}, {2, "b", "", 0, 10},
                                           {3, "c", "", 0, 10}, {4, "", "a", 1, 1}};
  const ConfusionMatrix m = ZoneConfusion(results, {"a", "b"});
  EXPECT_EQ(m.rows, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(m.Total(), 4);  // the unlabelled frame is left out
  EXPECT_EQ(m.Correct(), 1);
  EXPECT_EQ(m.Wrong(), 1);
  EXPECT_EQ(m.Undecided(), 2);
  EXPECT_EQ(m.counts[0], (std::vector<long>{1, 1, 0}));
  EXPECT_EQ(m.counts[2], (std::vector<long>{0, 0, 1}));
}

}  // namespace
}  // namespace slowmark::zones
