// End-to-end test of `slowmark sfa fit|apply`, run when the slowmark binary is available
// (ctest sets SLOWMARK_BIN; skipped otherwise).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

std::string Binary() {
  const char* dir = std::getenv("SLOWMARK_BIN");
  if (!dir) return "";
  const auto path = std::filesystem::path(dir) / "slowmark";
  return std::filesystem::exists(path) ? path.string() : "";
}

int RunCommand(const std::string& command, std::string* output) {
  const std::string full = command + " > out.txt 2>&1";
  const int status = std::system(full.c_str());
  if (output) *output = ReadFile("out.txt");
  return WEXITSTATUS(status);
}

TEST(CliSfa, FitPrintsDeltasAndApplyWritesFeatures) {
  const std::string bin = Binary();
  if (bin.empty()) GTEST_SKIP() << "slowmark binary not found (set SLOWMARK_BIN to its folder)";
  test::TempFolder dir("cli");
  std::filesystem::current_path(dir.path());
  const std::string input = (test::DataDir() / "mdp_sfa2_input.csv").string();
  std::string out;
  ASSERT_EQ(RunCommand(bin + " sfa fit --input " + input + " --output-dim 3 --degree 2 --out model", &out), 0) << out;
  EXPECT_NE(out.find("component,delta"), std::string::npos) << out;
  EXPECT_NE(out.find("1,0.00132"), std::string::npos) << out;  // MDP's Δ1 = 0.0013207
  ASSERT_EQ(RunCommand(bin + " sfa apply --model model --input " + input + " --out y.csv", &out), 0) << out;
  const CsvReader y("y.csv");
  EXPECT_EQ(y.header(), (std::vector<std::string>{"sf1", "sf2", "sf3"}));
  EXPECT_EQ(y.rows(), 700u);
  // Refuses to overwrite without --force; names the bad field of a bad file.
  EXPECT_EQ(RunCommand(bin + " sfa fit --input " + input + " --output-dim 3 --out model", &out), 2) << out;
  WriteFileAtomic("bad.csv", "a,b\n1,2\n3,x\n");
  EXPECT_EQ(RunCommand(bin + " sfa fit --input bad.csv --output-dim 1 --out m2", &out), 1) << out;
  EXPECT_NE(out.find("bad.csv:3: field 'b'"), std::string::npos) << out;
  WriteFileAtomic("c.csv", "a,b\n1,2\n1,2\n1,2\n");
  EXPECT_EQ(RunCommand(bin + " sfa fit --input c.csv --output-dim 1 --out m3", &out), 1) << out;
  EXPECT_NE(out.find("constant"), std::string::npos) << out;
  std::filesystem::current_path(std::filesystem::temp_directory_path());
}

}  // namespace
}  // namespace slowmark::sfa
