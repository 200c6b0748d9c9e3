// Every verb's outputs read back by their own readers (issue 24 §4): a writer must never emit
// what its reader rejects. One chain of verbs on a tiny simulated garden, as a user runs them;
// each output is then read with the library's reader for its format, and the table of readers
// below must name every output flag that `slowmark --list-outputs` reports.
#include <gtest/gtest.h>

#include <utility>

#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "anchors/anchors_csv.h"
#include "core/csv.h"
#include "core/recording.h"
#include "landmarks/detections.h"
#include "landmarks/detector.h"
#include "landmarks/labels.h"
#include "landmarks/landmark_spec.h"
#include "landmarks/views.h"
#include "localize/estimates.h"
#include "localize/localization_model.h"
#include "localize/zones/zone_model.h"
#include "poses/tum.h"
#include "sfa/linear_sfa.h"
#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

namespace slowmark {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunSlowmark;
using testing::WriteText;

// Every PNG under `path` (a file or a folder) decodes; returns how many there are.
int DecodablePngs(const fs::path& path) {
  std::vector<fs::path> files;
  if (fs::is_directory(path)) {
    for (const auto& e : fs::recursive_directory_iterator(path))
      if (e.path().extension() == ".png") files.push_back(e.path());
  } else {
    files.push_back(path);
  }
  for (const fs::path& f : files) EXPECT_FALSE(cv::imread(f.string(), cv::IMREAD_UNCHANGED).empty()) << f;
  return int(files.size());
}

nlohmann::json ParseJson(const fs::path& file) {
  nlohmann::json j;
  EXPECT_NO_THROW(j = nlohmann::json::parse(ReadText(file))) << file;
  return j;
}

class CliRoundTripTest : public testing::TempDirTest {
 protected:
  // Runs one verb (relative paths in root_); the test stops at the first failure.
  void Run(const std::string& args) {
    const testing::CliResult r = RunSlowmark("-q " + args, root_, root_);
    ASSERT_EQ(r.exit_code, 0) << "slowmark " << args << "\n" << r.err;
  }
  // ASSERT_NO_FATAL_FAILURE(Run(...)), shortened.
#define RUN(args) ASSERT_NO_FATAL_FAILURE(Run(args))
  fs::path P(const std::string& name) const { return root_ / name; }
  // Names the reader of one output flag of a verb. Each reader throws (slowmark::Error) or fails
  // an expectation when the file is not what the format promises.
  void Reader(const std::string& verb, const std::string& flag, std::function<void()> read) {
    readers_[verb][flag] = std::move(read);
  }

  // simulate, preview and anchors.
  void RecordingVerbs() {
    RUN("simulate --scene small --samples 1 --width 720 --height 120 --seed 11 --frames 60 --out rec");
    Reader("simulate", "--out", [&] {
      ReadRecordingOptions o;
      o.decode_images = true;
      EXPECT_EQ(ReadRecording(P("rec"), o).frames.size(), 60u);
    });
    RUN("preview --recording rec --out preview");
    Reader("preview", "--out", [&] { EXPECT_GE(DecodablePngs(P("preview")), 1); });
    RUN("anchors --recording rec --out anchors.csv");
    Reader("anchors", "--out", [&] { EXPECT_FALSE(ReadAnchors(P("anchors.csv")).empty()); });
  }

  // landmarks define, label, check, train and detect.
  void LandmarkVerbs() {
    RUN("landmarks define --recording rec --anchors anchors.csv --anchor 1 --offset above --out landmarks.json");
    Reader("landmarks define", "--out", [&] { EXPECT_EQ(ReadLandmarks(P("landmarks.json")).size(), 1u); });
    RUN("landmarks label --recording rec --anchors anchors.csv --landmarks landmarks.json --out labels.csv "
        "--yolo yolo --coco coco.json");
    Reader("landmarks label", "--out", [&] { EXPECT_FALSE(ReadLabels(P("labels.csv")).empty()); });
    Reader("landmarks label", "--yolo", [&] {
      int labels = 0;
      for (const auto& e : fs::directory_iterator(P("yolo") / "labels"))
        if (e.path().extension() == ".txt") {
          std::istringstream in(ReadText(e.path()));
          for (int id; in >> id;) {
            double v[4];
            for (double& x : v) ASSERT_TRUE(in >> x) << e.path();
            for (double x : v) EXPECT_TRUE(x >= 0 && x <= 1) << e.path() << ": normalized " << x;
            ++labels;
          }
        }
      EXPECT_EQ(size_t(labels), ReadLabels(P("labels.csv")).size());
    });
    Reader("landmarks label", "--coco", [&] {
      const nlohmann::json coco = ParseJson(P("coco.json"));
      EXPECT_EQ(coco.at("annotations").size(), ReadLabels(P("labels.csv")).size());
    });
    RUN("landmarks check --recording rec --anchors anchors.csv --landmarks landmarks.json --out check");
    Reader("landmarks check", "--out", [&] {
      for (const auto& e : fs::directory_iterator(P("check")))
        if (e.path().extension() == ".json") ParseJson(e.path());
      DecodablePngs(P("check"));
    });
    RUN("landmarks train --recording rec --labels labels.csv --anchors anchors.csv --landmarks landmarks.json --out detector");
    Reader("landmarks train", "--out", [&] { EXPECT_NO_THROW(LandmarkDetector::Load(P("detector"))); });
    RUN("landmarks detect --recording rec --detector detector --out detections.csv --sheet sheet.png");
    Reader("landmarks detect", "--out", [&] { ReadDetections(P("detections.csv")); });
    Reader("landmarks detect", "--sheet", [&] { EXPECT_EQ(DecodablePngs(P("sheet.png")), 1); });
  }

  // A failure leaves none of the outputs (issue 24 §2): a sheet named .txt is refused before the
  // detection runs (exit 2); coco.json's folder is a file, found after labels.csv was staged.
  void LateFailuresLeaveNothing() {
    const std::pair<std::string, int> late_failures[] = {
        {"landmarks detect --recording rec --detector detector --out d2.csv --sheet sheet.txt", 2},
        {"landmarks label --recording rec --anchors anchors.csv --landmarks landmarks.json --out l2.csv --yolo y2 "
         "--coco anchors.csv/coco.json",
         1}};
    for (const auto& [late, code] : late_failures) {
      const testing::CliResult r = RunSlowmark("-q " + late, root_, root_);
      EXPECT_EQ(r.exit_code, code) << late << "\n" << r.err;
      for (const char* f : {"d2.csv", "sheet.txt", "l2.csv", "l2.check.json", "y2"})
        EXPECT_FALSE(fs::exists(P(f))) << late << ": " << f << " was written";
    }
  }

  // landmarks views, map, localize, evaluate and report.
  void MapVerbs() {
    RUN("landmarks views --recording rec --detector detector --out views");
    Reader("landmarks views", "--out", [&] {
      for (int id : ViewStreamLandmarks(P("views"))) ReadViewStream(P("views"), id);
    });
    RUN("map --recording rec --landmarks landmarks.json --detector detector --keep-weak --out model");
    Reader("map", "--out", [&] { EXPECT_FALSE(ReadManifest(P("model")).estimators.empty()); });
    RUN("localize --recording rec --model model --out estimates.csv");
    Reader("localize", "--out", [&] { EXPECT_FALSE(ReadEstimates(P("estimates.csv")).empty()); });
    RUN("evaluate --recording rec --estimates estimates.csv --out metrics.json --scaling scaling.json --permutations 3");
    Reader("evaluate", "--out", [&] {
      ParseJson(P("metrics.json"));
      EXPECT_FALSE(ReadText(P("metrics.md")).empty());
    });
    // scaling.json's reader is `report --scaling`.
    RUN("report --recording rec --estimates estimates.csv --scaling scaling.json --out report");
    Reader("evaluate", "--scaling", [&] { EXPECT_TRUE(fs::exists(P("report") / "report.md")); });
    Reader("report", "--out", [&] { EXPECT_GE(DecodablePngs(P("report")), 1); });
  }

  // reproject, export, import and sfa; demo and poses colmap are read elsewhere.
  void OtherVerbs() {
    RUN("reproject --recording rec --to pinhole --width 160 --height 120 --out pinhole");
    Reader("reproject", "--out", [&] {
      ReadRecordingOptions o;
      o.decode_images = true;
      EXPECT_EQ(ReadRecording(P("pinhole"), o).frames.size(), 60u);
    });
    RUN("export --tum --recording rec --estimates estimates.csv --out tum");
    Reader("export", "--out", [&] {
      int files = 0;
      for (const auto& e : fs::directory_iterator(P("tum"))) files += !ReadTum(e.path()).empty();
      EXPECT_GE(files, 2);
    });
    RUN("import --images rec/images --fps 5 --camera panorama:60 --out imported");
    Reader("import", "--out", [&] { EXPECT_EQ(ReadRecording(P("imported")).frames.size(), 60u); });
    std::string csv = "a,b\n";
    for (int t = 0; t < 50; ++t) csv += std::to_string(std::sin(0.1 * t)) + "," + std::to_string(std::cos(0.37 * t)) + "\n";
    WriteText(P("x.csv"), csv);
    RUN("sfa fit --input x.csv --output-dim 1 --out sfa_model");
    Reader("sfa fit", "--out", [&] { EXPECT_NO_THROW(sfa::LinearSfa::Load(P("sfa_model"))); });
    RUN("sfa apply --model sfa_model --input x.csv --out y.csv");
    Reader("sfa apply", "--out", [&] { EXPECT_EQ(CsvReader(P("y.csv")).rows(), 50u); });
    // Covered elsewhere, because they take minutes: `demo` (DemoPipelineTest reads its recordings,
    // estimates and report back) and `poses colmap` (ColmapChain reads the recording it writes).
    Reader("demo", "--out", [] {});
    Reader("poses colmap", "--out", [] {});
  }

  // zones learn and eval; the matrix's reader is `report --zones-matrix`.
  void ZonesVerbs() {
    RUN("zones learn --recording rec --every 5 --max-images 3 --out zones");
    Reader("zones learn", "--out", [&] { EXPECT_FALSE(zones::ZoneModel::Load(P("zones")).zones().empty()); });
    RUN("zones eval --recording rec --model zones --every 2 --max-images 3 --out zones.csv --matrix matrix.csv");
    Reader("zones eval", "--out", [&] { EXPECT_EQ(CsvReader(P("zones.csv")).rows(), 30u); });
    RUN("report --zones-matrix matrix.csv --out zones_report");
    Reader("zones eval", "--matrix", [&] { EXPECT_EQ(DecodablePngs(P("zones_report") / "zones_matrix.png"), 1); });
  }

  // Every output named by Reader, read back.
  void ReadEveryOutputBack() {
    for (auto& [verb, flags] : readers_)
      for (auto& [flag, read] : flags) {
        SCOPED_TRACE(verb + " " + flag);
        try {
          read();
        } catch (const std::exception& e) {
          ADD_FAILURE() << "its reader refused it: " << e.what();
        }
      }
  }

  // The table names every output flag of every verb (slowmark --list-outputs).
  void ExpectEveryOutputFlagHasAReader() {
    const testing::CliResult list = RunSlowmark("--list-outputs", root_, root_);
    ASSERT_EQ(list.exit_code, 0) << list.err;
    std::istringstream in(list.out);
    for (std::string line; std::getline(in, line);) {
      const std::string verb = line.substr(0, line.find(':'));
      std::istringstream flags(line.substr(line.find(':') + 1));
      for (std::string flag; flags >> flag;)
        EXPECT_TRUE(readers_.count(verb) && readers_[verb].count(flag)) << verb << " " << flag << " is never read back";
    }
  }

  std::map<std::string, std::map<std::string, std::function<void()>>> readers_;  // verb -> flag -> reader
};

TEST_F(CliRoundTripTest, EveryVerbsOutputsReadBackWithTheirReaders) {
  ASSERT_NO_FATAL_FAILURE(RecordingVerbs());
  ASSERT_NO_FATAL_FAILURE(LandmarkVerbs());
  LateFailuresLeaveNothing();
  ASSERT_NO_FATAL_FAILURE(MapVerbs());
  ASSERT_NO_FATAL_FAILURE(OtherVerbs());
  ASSERT_NO_FATAL_FAILURE(ZonesVerbs());
  ReadEveryOutputBack();
  ExpectEveryOutputFlagHasAReader();
}

}  // namespace
}  // namespace slowmark
