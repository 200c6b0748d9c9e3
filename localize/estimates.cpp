#include "localize/estimates.h"

#include <cmath>
#include <map>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/limits.h"

namespace slowmark {
namespace {
bool KnownEstimator(const std::string& name) {
  if (name == "fused" || name == "fourier-sfa" || name == "prior" || name == "filtered") return true;
  if (name.rfind("landmark/", 0) != 0 || name.size() == 9 || name.size() > 9 + 7) return false;
  return name.find_first_not_of("0123456789", 9) == std::string::npos && std::stol(name.substr(9)) <= 1000000;
}

std::string RowKey(const Estimate& e) { return std::to_string(e.frame) + " " + e.estimator; }
}  // namespace

void CheckUniqueEstimates(const std::vector<Estimate>& rows, const std::string& file) {
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto [it, added] = first.emplace(RowKey(rows[i]), i);
    if (!added)
      throw Error(file + ": duplicate estimate: frame " + std::to_string(rows[i].frame) + " has two '" +
                  rows[i].estimator + "' rows (rows " + std::to_string(it->second + 1) + " and " +
                  std::to_string(i + 1) + " of the estimates read): the same estimates file given twice, or two " +
                  "runs of the same estimator? Give each run once");
  }
}

std::string LandmarkEstimatorName(int landmark_id) { return "landmark/" + std::to_string(landmark_id); }

namespace {
const std::vector<std::string> kHeader5 = {"frame", "estimator", "x", "y", "weight"};
const std::vector<std::string> kHeader7 = {"frame", "estimator", "x", "y", "weight", "support", "low_confidence"};
const std::vector<std::string> kHeader9 = {"frame", "estimator", "x", "y", "weight", "support", "low_confidence",
                                           "yaw", "sigma"};
const std::vector<std::string> kHeader10 = {"frame", "estimator", "x", "y", "weight", "support", "low_confidence",
                                            "yaw", "sigma", "expected_error"};

std::string OptionalFixed(const std::optional<double>& v) { return v ? FormatFixed(*v, 4) : ""; }
}  // namespace

std::string EstimatesCsv(const std::vector<Estimate>& rows) {
  bool pose_columns = false, error_column = false;
  for (const Estimate& e : rows) {
    pose_columns = pose_columns || e.yaw || e.sigma;
    error_column = error_column || e.expected_error_m;
  }
  pose_columns = pose_columns || error_column;
  CsvWriter csv(error_column ? kHeader10 : pose_columns ? kHeader9 : kHeader7);
  for (const Estimate& e : rows) {
    std::vector<std::string> fields = {std::to_string(e.frame), e.estimator, FormatFixed(e.x, 4), FormatFixed(e.y, 4),
                                       FormatNumber(e.weight), OptionalFixed(e.support), e.low_confidence ? "1" : "0"};
    if (pose_columns) {
      fields.push_back(OptionalFixed(e.yaw));
      fields.push_back(OptionalFixed(e.sigma));
    }
    if (error_column) fields.push_back(OptionalFixed(e.expected_error_m));
    csv.AddRow(fields);
  }
  return csv.str();
}

void WriteEstimates(const std::filesystem::path& file, const std::vector<Estimate>& rows) {
  WriteFileAtomic(file, EstimatesCsv(rows));
}

std::vector<Estimate> ReadEstimateFiles(const std::vector<std::string>& files) {
  std::vector<Estimate> all;
  for (const std::string& f : files) {
    const std::vector<Estimate> rows = ReadEstimates(f);
    all.insert(all.end(), rows.begin(), rows.end());
  }
  return all;
}

std::vector<Estimate> ReadEstimates(const std::filesystem::path& file) {
  const CsvReader csv(file);
  if (csv.header() != kHeader10 && csv.header() != kHeader9 && csv.header() != kHeader7 && csv.header() != kHeader5)
    ThrowAt(file.string(), 1, "",
            "expected the header frame,estimator,x,y,weight,support,low_confidence[,yaw,sigma[,expected_error]]");
  const bool has_support = csv.header().size() >= kHeader7.size();
  const bool has_pose = csv.header().size() >= kHeader9.size();
  const bool has_error = csv.header().size() == kHeader10.size();
  const size_t f = csv.RequireColumn("frame"), e = csv.RequireColumn("estimator"), x = csv.RequireColumn("x"),
               y = csv.RequireColumn("y"), w = csv.RequireColumn("weight");
  std::vector<Estimate> rows;
  std::map<std::string, size_t> seen;  // (frame, estimator) -> row
  for (size_t r = 0; r < csv.rows(); ++r) {
    Estimate est;
    est.frame = csv.Integer(r, f);
    if (est.frame < 0) csv.Fail(r, f, "must be >= 0");
    est.estimator = csv.Field(r, e);
    if (!KnownEstimator(est.estimator))
      csv.Fail(r, e, "unknown estimator '" + est.estimator +
                         "' (fused, landmark/<id> with id 0..1000000, fourier-sfa, prior or filtered)");
    const auto [it, added] = seen.emplace(RowKey(est), r);
    if (!added)
      csv.Fail(r, e, "duplicate estimate: frame " + std::to_string(est.frame) + " already has a '" + est.estimator +
                         "' row on line " + std::to_string(csv.line(it->second)));
    est.x = csv.NumberWithin(r, x, kMaxPositionM, "m");
    est.y = csv.NumberWithin(r, y, kMaxPositionM, "m");
    est.weight = csv.Number(r, w);
    if (est.weight < 0) csv.Fail(r, w, "must be >= 0");
    if (est.weight > 1e9) csv.Fail(r, w, "out of range (must be <= 1e9 1/m)");
    if (has_support) {
      est.support = csv.OptionalNumber(r, 5);
      if (est.support && *est.support < 0) csv.Fail(r, 5, "must be >= 0");
      const std::string& low = csv.Field(r, 6);
      if (low != "0" && low != "1") csv.Fail(r, 6, "must be 0 or 1");
      est.low_confidence = low == "1";
    }
    if (has_pose) {
      est.yaw = csv.OptionalNumber(r, 7);
      if (est.yaw && std::abs(*est.yaw) > kMaxAngleRad) csv.Fail(r, 7, "out of range (|yaw| <= 1e6 rad)");
      est.sigma = csv.OptionalNumber(r, 8);
      if (est.sigma && (*est.sigma < 0 || *est.sigma > kMaxPositionM)) csv.Fail(r, 8, "must be in 0..1e4 m");
    }
    if (has_error) {
      est.expected_error_m = csv.OptionalNumber(r, 9);
      if (est.expected_error_m && !(*est.expected_error_m > 0 && *est.expected_error_m <= kMaxPositionM))
        csv.Fail(r, 9, "must be in (0, 1e4] m");
    }
    rows.push_back(est);
  }
  return rows;
}

}  // namespace slowmark
