// Verb group `slowmark sfa` (issue 3): Slow Feature Analysis on CSV time series, for researchers.
//   slowmark sfa fit   --input X.csv --output-dim K [--degree 1|2] --out MODEL
//   slowmark sfa apply --model MODEL --input X.csv --out Y.csv
// The input CSV has a header and one row per time step; every column is an input dimension,
// except an optional `sequence` column: consecutive rows with the same value form one sequence,
// and no time derivative is taken across a change of value. Degree 1 trains linear SFA
// (model type linear_sfa), degree 2 an SFA2 node (quadratic expansion, then SFA; model type
// sfa_node). The model folder follows docs/sfa.md; it also records the input column names,
// which `apply` requires (in any order).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "sfa/linear_sfa.h"
#include "core/model_folder.h"
#include "sfa/sfa_node.h"
#include "tools/cli_common.h"

namespace slowmark::cli {
namespace {

struct SfaFitArgs {
  std::string input, out;
  int output_dim = 0;
  int degree = 1;
  double rank_threshold = 1e-10;
  double noise = 0.0;
  bool force = false;
};

struct SfaApplyArgs {
  std::string model, input, out;
};

// The feature columns of a CSV (all but `sequence`).
std::vector<std::string> FeatureColumns(const CsvReader& csv) {
  std::vector<std::string> names;
  for (const auto& name : csv.header())
    if (name != "sequence") names.push_back(name);
  if (names.empty()) ThrowAt(csv.path(), 1, "", "no input columns (only 'sequence')");
  return names;
}

// Rows of the named columns, split into sequences at changes of the `sequence` column.
std::vector<sfa::RowMatrix> ReadSequences(const CsvReader& csv, const std::vector<std::string>& names) {
  if (csv.rows() == 0) ThrowAt(csv.path(), 2, "", "no data rows");
  std::vector<size_t> cols;
  for (const auto& name : names) cols.push_back(csv.RequireColumn(name));
  const int seq = csv.Column("sequence");
  std::vector<sfa::RowMatrix> sequences;
  size_t start = 0;
  for (size_t r = 1; r <= csv.rows(); ++r) {
    const bool ends = r == csv.rows() || (seq >= 0 && csv.Field(r, size_t(seq)) != csv.Field(r - 1, size_t(seq)));
    if (!ends) continue;
    sfa::RowMatrix m(long(r - start), long(cols.size()));
    for (size_t i = start; i < r; ++i)
      for (size_t c = 0; c < cols.size(); ++c) m(long(i - start), long(c)) = csv.Number(i, cols[c]);
    sequences.push_back(std::move(m));
    start = r;
  }
  return sequences;
}

sfa::RowMatrix Stack(const std::vector<sfa::RowMatrix>& parts) {
  long n = 0;
  for (const auto& p : parts) n += long(p.rows());
  sfa::RowMatrix out(n, parts.front().cols());
  long at = 0;
  for (const auto& p : parts) {
    out.middleRows(at, p.rows()) = p;
    at += long(p.rows());
  }
  return out;
}

void CheckFitArgs(const SfaFitArgs& a) {
  if (a.noise > 0 && a.degree == 1) throw UsageError("--noise applies to --degree 2 only");
}

void FitAndSave(const SfaFitArgs& a);

void PrintDeltas(const Eigen::VectorXd& delta, long samples, size_t sequences, int rank_deficit) {
  std::printf("trained on %ld samples in %zu sequence(s)", samples, sequences);
  if (rank_deficit > 0) std::printf(", %d input direction(s) dropped by the PCA rank reduction", rank_deficit);
  std::printf("\ncomponent,delta\n");
  for (int j = 0; j < delta.size(); ++j) std::printf("%d,%s\n", j + 1, FormatNumber(delta(j)).c_str());
}

void RunFit(const SfaFitArgs& a) {
  try {
    FitAndSave(a);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.rfind(a.input, 0) == 0) throw;  // already names the file
    throw Error(a.input + ": " + message);
  }
}

void FitAndSave(const SfaFitArgs& a) {
  CheckFitArgs(a);
  const CsvReader csv(a.input);
  const std::vector<std::string> names = FeatureColumns(csv);
  const auto sequences = ReadSequences(csv, names);
  std::unique_ptr<ModelWriter> writer;
  if (a.degree == 1) {
    sfa::LinearSfaOptions options;
    options.output_dim = a.output_dim;
    options.rank_threshold = a.rank_threshold;
    options.Check();
    const sfa::LinearSfa model = sfa::FitLinearSfa(sequences, options);
    writer = std::make_unique<ModelWriter>("linear_sfa");
    writer->meta()["sfa"] = model.Write(*writer, "sfa.");
    PrintDeltas(model.delta(), long(csv.rows()), sequences.size(), model.rank_deficit());
  } else {
    sfa::SfaNodeOptions options;
    options.reduce_dim = 0;
    options.output_dim = a.output_dim;
    options.rank_threshold = a.rank_threshold;
    options.noise_std = a.noise;
    options.Check();
    const sfa::SfaNode model = sfa::FitSfaNode(sequences, options);
    writer = std::make_unique<ModelWriter>("sfa_node");
    writer->meta()["node"] = model.Write(*writer, "node.");
    PrintDeltas(model.delta(), long(csv.rows()), sequences.size(), model.slow().rank_deficit());
  }
  writer->meta()["columns"] = names;
  writer->meta()["trained_on"] = {{"file", a.input}, {"samples", csv.rows()}, {"sequences", sequences.size()}};
  writer->Save(a.out, a.force);
  Wrote() << "wrote " << a.out << "\n";
}

void RunApply(const SfaApplyArgs& a) {
  const ModelReader reader = ModelReader::Load(a.model);
  const CsvReader csv(a.input);
  std::vector<std::string> names = reader.meta().contains("columns")
                                       ? reader.Meta<std::vector<std::string>>(reader.meta(), "columns")
                                       : FeatureColumns(csv);
  const sfa::RowMatrix x = Stack(ReadSequences(csv, names));
  sfa::RowMatrix y;
  if (reader.type() == "linear_sfa") {
    const auto model = sfa::LinearSfa::Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "sfa"), "sfa.");
    if (model.input_dim() != int(x.cols())) ThrowAt(a.input, 1, "", "column count does not match the model");
    y = model.Apply(x);
  } else if (reader.type() == "sfa_node") {
    const auto model = sfa::SfaNode::Read(reader, reader.Meta<nlohmann::json>(reader.meta(), "node"), "node.");
    if (model.input_dim() != int(x.cols())) ThrowAt(a.input, 1, "", "column count does not match the model");
    y = model.Apply(x);
  } else {
    throw Error(a.model + "/model.json: field 'type': '" + reader.type() +
                "' is not an SFA model for this verb (expected linear_sfa or sfa_node)");
  }
  std::vector<std::string> header;
  for (int j = 0; j < y.cols(); ++j) header.push_back("sf" + std::to_string(j + 1));
  CsvWriter out(header);
  std::vector<std::string> row(size_t(y.cols()));
  for (long r = 0; r < y.rows(); ++r) {
    for (long j = 0; j < y.cols(); ++j) row[size_t(j)] = FormatNumber(y(r, j));
    out.AddRow(row);
  }
  WriteFileAtomic(a.out, out.str());
  Wrote() << "wrote " << a.out << ": " << y.rows() << " rows x " << y.cols() << " slow features\n";
}

}  // namespace

void AddSfaCommand(CLI::App& app) {
  CLI::App* sfa = app.add_subcommand("sfa", "Slow Feature Analysis on CSV time series (fit a model, apply it)");
  sfa->require_subcommand(1);

  auto fit_args = std::make_shared<SfaFitArgs>();
  CLI::App* fit = sfa->add_subcommand(
      "fit",
      "Train linear SFA (degree 1) or an SFA2 node (degree 2: quadratic expansion, then SFA) and print the\n"
      "Delta-values (mean squared time derivative of each unit-variance output, slowest first).\n"
      "Input: CSV with a header, one row per time step; an optional 'sequence' column separates sequences.");
  Input(fit->add_option("--input", fit_args->input, "Input CSV (header; numeric columns; optional 'sequence')"))
      ->required()->check(CLI::ExistingFile);
  fit->add_option("--output-dim", fit_args->output_dim, "Number of slow features K (>= 1)")
      ->required()->check(CLI::Range(1, 1000000));
  fit->add_option("--degree", fit_args->degree, "1: linear SFA, 2: quadratic expansion then SFA")
      ->check(CLI::IsMember({1, 2}))->capture_default_str();
  fit->add_option("--rank-threshold", fit_args->rank_threshold,
                  "Relative eigenvalue below which input directions are dropped (PCA rank reduction)")
      ->check(CLI::Range(0.0, 0.999))->capture_default_str();
  fit->add_option("--noise", fit_args->noise, "Std. dev. of training noise on the expansion (degree 2)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  Output(fit->add_option("--out", fit_args->out, "Output model folder"))->required();
  fit->add_flag("--force", fit_args->force, "Replace the model folder if it exists");
  SetCallback(fit, [fit_args]() { RunFit(*fit_args); });

  auto apply_args = std::make_shared<SfaApplyArgs>();
  CLI::App* apply = sfa->add_subcommand(
      "apply", "Apply a model from 'slowmark sfa fit' to a CSV; writes one column per slow feature (sf1..sfK)");
  Input(apply->add_option("--model", apply_args->model, "Model folder written by 'slowmark sfa fit'"))->required();
  Input(apply->add_option("--input", apply_args->input, "Input CSV with the training columns (any order)"))
      ->required()->check(CLI::ExistingFile);
  Output(apply->add_option("--out", apply_args->out, "Output CSV"))->required();
  SetCallback(apply, [apply_args]() { RunApply(*apply_args); });
}

}  // namespace slowmark::cli
