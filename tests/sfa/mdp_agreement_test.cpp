// Agreement with MDP (python3-mdp), the reference semantics of the sfa layer:
//  - golden files made by tests/sfa/data/make_golden.py with MDP (run everywhere);
//  - a live comparison on fresh data when a python3 with mdp is available (skipped otherwise).
// Criteria (issue 3): Δ-values within 1 %, per-component |output correlation| > 0.999.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "sfa/linear_sfa.h"
#include "sfa/sfa_node.h"
#include "tests/sfa/sfa_test_util.h"

namespace slowmark::sfa {
namespace {

using test::Correlation;
using test::DataDir;
using test::ReadSequences;
using test::Stack;

struct Fit {
  Eigen::VectorXd delta;
  RowMatrix output;
};

Fit FitSlowmark(const std::vector<RowMatrix>& sequences, int degree, int output_dim) {
  if (degree == 1) {
    LinearSfaOptions options;
    options.output_dim = output_dim;
    const LinearSfa sfa = FitLinearSfa(sequences, options);
    return {sfa.delta(), sfa.Apply(Stack(sequences))};
  }
  SfaNodeOptions options;
  options.reduce_dim = 0;
  options.output_dim = output_dim;
  const SfaNode node = FitSfaNode(sequences, options);
  return {node.delta(), node.Apply(Stack(sequences))};
}

void ExpectAgreement(const Fit& ours, const Eigen::VectorXd& mdp_delta, const RowMatrix& mdp_output) {
  ASSERT_EQ(ours.delta.size(), mdp_delta.size());
  ASSERT_EQ(ours.output.rows(), mdp_output.rows());
  ASSERT_EQ(ours.output.cols(), mdp_output.cols());
  for (int j = 0; j < mdp_delta.size(); ++j) {
    EXPECT_NEAR(ours.delta(j), mdp_delta(j), 0.01 * std::abs(mdp_delta(j))) << "delta " << j;
    const double corr = Correlation(ours.output.col(j), mdp_output.col(j));
    EXPECT_GT(std::abs(corr), 0.999) << "component " << j << " correlation " << corr;
  }
}

void CheckGolden(const std::string& kind, int degree) {
  const auto input = ReadSequences(DataDir() / ("mdp_" + kind + "_input.csv"));
  const RowMatrix delta = Stack(ReadSequences(DataDir() / ("mdp_" + kind + "_delta.csv")));
  const RowMatrix output = Stack(ReadSequences(DataDir() / ("mdp_" + kind + "_output.csv")));
  ASSERT_GT(input.size(), 1u) << "golden input should hold several sequences";
  ExpectAgreement(FitSlowmark(input, degree, int(output.cols())), delta.col(0), output);
}

TEST(MdpAgreement, GoldenLinearSfa) { CheckGolden("linear", 1); }
TEST(MdpAgreement, GoldenSfa2Node) { CheckGolden("sfa2", 2); }

// A python3 that can import mdp, or empty.
std::string FindPythonWithMdp() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("SLOWMARK_PYTHON")) candidates.push_back(env);
  candidates.push_back("/usr/bin/python3");
  candidates.push_back("python3");
  for (const auto& python : candidates) {
    const std::string command = "\"" + python + "\" -c \"import mdp\" > /dev/null 2>&1";
    if (std::system(command.c_str()) == 0) return python;
  }
  return "";
}

std::vector<RowMatrix> FreshData(int degree, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const int dim = degree == 1 ? 7 : 3;
  RowMatrix mixing(dim, dim);
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) mixing(i, j) = normal(rng);
  std::vector<RowMatrix> out;
  for (int s = 0; s < 3; ++s) {
    const int n = 250 + 50 * s;
    RowMatrix sources(n, dim);
    for (int t = 0; t < n; ++t)
      for (int j = 0; j < dim; ++j)
        sources(t, j) = std::sin(2 * M_PI * (1 + 2 * j) * t / n + s + 0.3 * j) + 0.05 * normal(rng);
    out.push_back(sources * mixing);
  }
  return out;
}

void WriteWithSequence(const std::filesystem::path& file, const std::vector<RowMatrix>& sequences) {
  std::vector<std::string> header = {"sequence"};
  for (int j = 0; j < sequences.front().cols(); ++j) header.push_back("x" + std::to_string(j + 1));
  CsvWriter csv(header);
  for (size_t s = 0; s < sequences.size(); ++s) {
    for (int r = 0; r < sequences[s].rows(); ++r) {
      std::vector<std::string> row = {std::to_string(s)};
      for (int j = 0; j < sequences[s].cols(); ++j) row.push_back(FormatNumber(sequences[s](r, j)));
      csv.AddRow(row);
    }
  }
  WriteFileAtomic(file, csv.str());
}

void CheckLive(int degree, int output_dim) {
  const std::string python = FindPythonWithMdp();
  if (python.empty()) GTEST_SKIP() << "no python3 with mdp (install python3-mdp or set SLOWMARK_PYTHON); "
                                      "the golden-file tests still check agreement";
  test::TempFolder dir("mdp_live");
  const auto data = FreshData(degree, 11u + unsigned(degree));
  WriteWithSequence(dir.path() / "input.csv", data);
  const std::string command = "\"" + python + "\" \"" + (DataDir() / "make_golden.py").string() + "\" --fit \"" +
                              (dir.path() / "input.csv").string() + "\" --degree " + std::to_string(degree) +
                              " --output-dim " + std::to_string(output_dim) + " --out-prefix \"" +
                              (dir.path() / "mdp").string() + "\"";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const RowMatrix delta = Stack(ReadSequences(dir.path() / "mdp_delta.csv"));
  const RowMatrix output = Stack(ReadSequences(dir.path() / "mdp_output.csv"));
  ExpectAgreement(FitSlowmark(data, degree, output_dim), delta.col(0), output);
}

TEST(MdpAgreement, LiveLinearSfa) { CheckLive(1, 5); }
TEST(MdpAgreement, LiveSfa2Node) { CheckLive(2, 4); }

}  // namespace
}  // namespace slowmark::sfa
