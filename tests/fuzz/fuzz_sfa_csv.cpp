// Fuzz target: the CSV reader (core/csv.h) as `slowmark sfa fit / apply` use it.
//   first byte % 2 = 0: the input of `sfa fit`: CsvReader, then the feature columns and the
//                       sequences as tools/cli_sfa.cpp reads them (FeatureColumns and
//                       ReadSequences, copied here: they are private to the CLI);
//                    1: CsvReader, then every field through Number, OptionalNumber, Integer and
//                       NumberWithin (each may refuse the field with an Error).
#include <cstdint>

#include "core/csv.h"
#include "core/error.h"
#include <Eigen/Core>
#include "tests/fuzz/fuzz_util.h"

namespace {

using slowmark::CsvReader;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  // as sfa::RowMatrix

// As tools/cli_sfa.cpp: every column but `sequence`.
std::vector<std::string> FeatureColumns(const CsvReader& csv) {
  std::vector<std::string> names;
  for (const auto& name : csv.header())
    if (name != "sequence") names.push_back(name);
  if (names.empty()) slowmark::ThrowAt(csv.path(), 1, "", "no input columns (only 'sequence')");
  return names;
}

// As tools/cli_sfa.cpp: rows split into sequences at changes of the `sequence` column.
std::vector<RowMatrix> ReadSequences(const CsvReader& csv, const std::vector<std::string>& names) {
  if (csv.rows() == 0) slowmark::ThrowAt(csv.path(), 2, "", "no data rows");
  std::vector<size_t> cols;
  for (const auto& name : names) cols.push_back(csv.RequireColumn(name));
  const int seq = csv.Column("sequence");
  std::vector<RowMatrix> sequences;
  size_t start = 0;
  for (size_t r = 1; r <= csv.rows(); ++r) {
    const bool ends = r == csv.rows() || (seq >= 0 && csv.Field(r, size_t(seq)) != csv.Field(r - 1, size_t(seq)));
    if (!ends) continue;
    RowMatrix m(long(r - start), long(cols.size()));
    for (size_t i = start; i < r; ++i)
      for (size_t c = 0; c < cols.size(); ++c) m(long(i - start), long(c)) = csv.Number(i, cols[c]);
    sequences.push_back(std::move(m));
    start = r;
  }
  return sequences;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const auto file = fuzz::WriteScratch("input.csv", fuzz::Rest(data, size));
  try {
    const CsvReader csv(file);
    if (data[0] % 2 == 0) {
      (void)ReadSequences(csv, FeatureColumns(csv));
      return 0;
    }
    for (size_t r = 0; r < csv.rows(); ++r) {
      (void)csv.line(r);
      for (size_t c = 0; c < csv.header().size(); ++c) {
        try { (void)csv.Number(r, c); } catch (const Error&) {}
        try { (void)csv.OptionalNumber(r, c); } catch (const Error&) {}
        try { (void)csv.Integer(r, c); } catch (const Error&) {}
        try { (void)csv.NumberWithin(r, c, 1e4, "m"); } catch (const Error&) {}
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
