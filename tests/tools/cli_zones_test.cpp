// slowmark zones learn / eval through the built binary (issue 27): oracle and piped interactive
// learning give the same model, bad answers leave no model, eval writes its rows and matrix.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/recording.h"
#include "tests/tools/cli_run.h"
#include "tests/zones/zone_test_util.h"

namespace slowmark::testing {
namespace {

class CliZonesTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    WriteZoneRecording(root_ / "rec", {"front lawn", "orchard", "patio"}, 5);
  }
  std::string Rec() const { return "--recording '" + (root_ / "rec").string() + "'"; }
  std::string P(const std::string& name) const { return "'" + (root_ / name).string() + "'"; }
};

TEST_F(CliZonesTest, PipedAnswersGiveTheOracleModel) {
  const CliResult oracle = RunSlowmark("zones learn " + Rec() + " --out " + P("oracle") + " --every 3 --max-images 2", root_);
  ASSERT_EQ(oracle.exit_code, 0) << oracle.err;
  EXPECT_NE(oracle.out.find("answers asked for: "), std::string::npos) << oracle.out;
  // The zone of every asked frame (0, 3, 6, 9, 12), as a user would type it.
  const Recording rec = ReadRecording(root_ / "rec");
  std::string typed;
  for (size_t k = 0; k < rec.frames.size(); k += 3) typed += rec.frames[k].zone + "\n";
  WriteText(root_ / "answers.txt", typed);
  const CliResult typed_run = RunSlowmark("zones learn " + Rec() + " --out " + P("typed") +
                                              " --every 3 --max-images 2 --interactive < " + P("answers.txt"),
                                          root_);
  ASSERT_EQ(typed_run.exit_code, 0) << typed_run.err;
  EXPECT_NE(typed_run.err.find("frame 0 ("), std::string::npos) << typed_run.err;  // the question was shown
  EXPECT_EQ(ReadFile(root_ / "typed" / "words.bin"), ReadFile(root_ / "oracle" / "words.bin"));
  const std::string answers = oracle.out.substr(oracle.out.find("answers asked for: "));
  EXPECT_EQ(answers.substr(0, answers.find('(')),
            typed_run.out.substr(typed_run.out.find("answers asked for: ")).substr(0, answers.find('(')));

  // Continue learning into the model, then evaluate it.
  const CliResult more = RunSlowmark("zones learn " + Rec() + " --model " + P("oracle") + " --out " + P("more") +
                                         " --every 1 --max-images 2", root_);
  ASSERT_EQ(more.exit_code, 0) << more.err;
  const CliResult eval = RunSlowmark("zones eval " + Rec() + " --model " + P("more") + " --out " + P("results.csv") +
                                         " --matrix " + P("matrix.csv") + " --max-images 3", root_);
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_NE(eval.out.find("no decision"), std::string::npos) << eval.out;
  EXPECT_NE(eval.out.find("15 frames: "), std::string::npos) << eval.out;
  const std::string csv = ReadText(root_ / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,truth,predicted,quality,images_used");
  EXPECT_EQ(ReadText(root_ / "matrix.csv").substr(0, 6), "truth,");
}

TEST_F(CliZonesTest, BadAnswersLeaveNoModel) {
  struct Case {
    std::string typed, message;
  };
  for (const Case& c : {Case{"frnt lawn\n", "stdin:1: field 'answer': unknown zone 'frnt lawn' for frame 0"},
                        Case{"front lawn\n\n", "stdin:2: field 'answer': empty answer for frame 3"},
                        Case{"front lawn\n", "stdin:2: field 'answer': end of input before the answer for frame 3"}}) {
    WriteText(root_ / "answers.txt", c.typed);
    const CliResult r = RunSlowmark(
        "zones learn " + Rec() + " --out " + P("model") + " --every 3 --interactive < " + P("answers.txt"), root_);
    EXPECT_EQ(r.exit_code, 1) << c.typed;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(root_ / "model")) << c.typed;
  }
  // A model folder that is not there: one line naming it, and no results file.
  const CliResult none = RunSlowmark("zones eval " + Rec() + " --model " + P("missing") + " --out " + P("r.csv"), root_);
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("not a zone model"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(root_ / "r.csv"));
}

}  // namespace
}  // namespace slowmark::testing
