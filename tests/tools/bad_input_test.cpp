// The bad-input matrix (issue 24 §5): one row per hostile input of issue 24 §3-§4, run through
// the built binary. Each row states the command (on tiny inputs made here), the expected exit
// code (2: usage error, refused before any work; 1: bad input file), a fragment of the one-line
// message, and that nothing was written: the outputs do not exist afterwards and the case's
// folder holds exactly the inputs it held before.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/checksum.h"
#include "localize/localization_model.h"
#include "sfa/linear_sfa.h"
#include "tests/core/sample_recording.h"
#include "tests/core/test_dir.h"
#include "tests/tools/cli_run.h"

namespace slowmark::testing {
namespace {

namespace fs = std::filesystem;

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

// A header and rows of `columns` numeric columns (a0, a1, ...), for `sfa fit`.
std::string WideCsv(int columns, int rows) {
  std::string text;
  for (int c = 0; c < columns; ++c) text += (c ? ",a" : "a") + std::to_string(c);
  text += "\n";
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) text += (c ? "," : "") + std::to_string((r * 7 + c * 13) % 17);
    text += "\n";
  }
  return text;
}

// anchors.csv with tag 3 in every frame of the sample recording (frames 10..14).
std::string AnchorsCsv() {
  std::string text = "frame,id,x,y,w,h,source,score\n";
  for (int f = 10; f < 15; ++f) text += std::to_string(f) + ",3,20,4,8,6,detector,50\n";
  return text;
}

std::string LandmarksJson(const std::string& id, const std::string& offset) {
  return R"({"format": "slowmark-landmarks", "format_version": 1, "landmarks": [
  {"id": )" + id + R"(, "name": "x", "anchor": 3, "offset": )" + offset + R"(, "size": [1, 1], "mode": "box"}]})" "\n";
}

// estimates.csv rows for frames 10..14 of the sample recording.
std::string EstimatesCsv() {
  std::string text = "frame,estimator,x,y,weight,support,low_confidence\n";
  for (int f = 10; f < 15; ++f) {
    text += std::to_string(f) + ",fused,1,2,1,,0\n";
    text += std::to_string(f) + ",landmark/0,1,2,1,,0\n";
  }
  return text;
}

// model.json of a localization model whose one estimator has fusion weight `weight`.
std::string LocalizationModelJson(double weight) {
  nlohmann::json e = {{"name", "landmark/0"},       {"folder", "landmark_0"}, {"landmark_id", 0},
                      {"weight", weight},           {"validation_median_m", 0.5}, {"validation_mean_m", 0.6},
                      {"train_median_m", 0.3},      {"train_samples", 100},   {"validation_samples", 20},
                      {"lambda", 0.01}};
  nlohmann::json j = {{"format", "slowmark-localization-model"},
                      {"version", kLocalizationModelVersion},
                      {"method", "landmark-sfa"},
                      {"camera", CameraModel::Panorama(64, 16, 1.0).ToJson()},
                      {"options", nlohmann::json::object()},
                      {"detector", "detector"},
                      {"estimators", {e}},
                      {"files", nlohmann::json::object()}};
  SealManifest(&j);  // sealed, as a faulty writer would have
  return j.dump(2) + "\n";
}

struct Case {
  std::string name;
  // Makes the inputs in `dir` and returns the arguments (everything after `slowmark`).
  std::function<std::string(const fs::path& dir)> setup;
  int exit_code;
  std::string fragment;              // of stderr
  std::vector<std::string> outputs;  // relative to dir: must not exist afterwards
  unsigned memory_limit_kb = 0;      // > 0: run under `ulimit -v` (to provoke std::bad_alloc)
};

// As RunSlowmark, optionally under a virtual memory limit.
CliResult RunCase(const std::string& args, const fs::path& dir, unsigned memory_limit_kb) {
  if (memory_limit_kb == 0) return RunSlowmark(args, dir);
  const fs::path out = dir / "cli_stdout.txt", err = dir / "cli_stderr.txt";
  const std::string command = "ulimit -v " + std::to_string(memory_limit_kb) + "; '" + SlowmarkBinary().string() +
                              "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());  // sh -c: ulimit applies to slowmark only
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

// Every file under dir (relative paths) with its contents, but the captured stdout / stderr.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind("cli_std", 0) == 0) continue;
    files[rel] = e.is_regular_file() ? ReadText(e.path()) : std::string("<dir>");
  }
  return files;
}

// The sample recording in d/rec.
fs::path Rec(const fs::path& d) {
  WriteSampleRecording(d / "rec");
  return d / "rec";
}

// The sample recording with anchors.csv beside it.
fs::path WithAnchors(const fs::path& d) {
  const fs::path r = Rec(d);
  WriteText(d / "anchors.csv", AnchorsCsv());
  return r;
}

// `landmarks label` on a landmarks.json with this id and offset.
Case LabelCase(const std::string& name, const std::string& id, const std::string& offset,
               const std::string& fragment) {
  return Case{name,
              [id, offset](const fs::path& d) {
                const fs::path r = WithAnchors(d);
                WriteText(d / "landmarks.json", LandmarksJson(id, offset));
                return "landmarks label --recording " + Q(r) + " --anchors " + Q(d / "anchors.csv") +
                       " --landmarks " + Q(d / "landmarks.json") + " --out " + Q(d / "labels.csv");
              },
              1, fragment, {"labels.csv"}};
}

// `inspect` on the sample recording with line `line` of `file` replaced by `text`.
Case InspectCase(const std::string& name, const std::string& file, int line, const std::string& text,
                 const std::string& fragment) {
  return Case{name,
              [file, line, text](const fs::path& d) {
                const fs::path r = Rec(d);
                ReplaceLine(r / file, line, text);
                return "inspect --recording " + Q(r);
              },
              1, fragment, {}};
}

const char kSim[] = "simulate --scene small --samples 1 --width 144 --height 24 -q ";

// §3: no input hangs the tool or eats memory.
std::vector<Case> ResourceCases() {
  return {
      {"define --box 1e308 (looped forever)",
       [](const fs::path& d) {
         const fs::path r = WithAnchors(d);
         return "landmarks define --recording " + Q(r) + " --anchors " + Q(d / "anchors.csv") +
                " --anchor 3 --frame 10 --box 1e308,2,10,10 --out " + Q(d / "landmarks.json");
       },
       2, "--box: 1e+308,2,10,10 is out of range", {"landmarks.json"}},
      {"sfa fit 3 rows x 10^4 columns (2.4 GB, hung)",
       [](const fs::path& d) {
         WriteText(d / "x.csv", WideCsv(10000, 3));
         return "sfa fit --input " + Q(d / "x.csv") + " --output-dim 1 --out " + Q(d / "model");
       },
       1, "10000 input dimensions exceed the limit of 8192", {"model"}},
      {"sfa fit --degree 2 on 300 columns (bare std::bad_alloc)",
       [](const fs::path& d) {
         WriteText(d / "x.csv", WideCsv(300, 3));
         return "sfa fit --input " + Q(d / "x.csv") + " --degree 2 --output-dim 1 --out " + Q(d / "model");
       },
       1, "degree-2 expansion of 300 inputs): 45450 input dimensions exceed the limit", {"model"}},
      {"simulate --frames 2147483647 (5.6 GB before a frame)",
       [](const fs::path& d) { return std::string(kSim) + "--frames 2147483647 --out " + Q(d / "sim"); }, 2,
       "SimulateOptions.frames: must be 0..1000000", {"sim"}},
      {"evaluate --permutations 1000000000 (hung)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "est.csv", EstimatesCsv());
         return "evaluate --recording " + Q(r) + " --estimates " + Q(d / "est.csv") + " --scaling " +
                Q(d / "scaling.json") + " --permutations 1000000000 --out " + Q(d / "metrics.json");
       },
       2, "ScalingOptions.permutations: must be 1..100000", {"scaling.json", "metrics.json", "metrics.md"}},
      {"out of memory is a sentence naming the verb, not a bare std::bad_alloc",
       [](const fs::path& d) {
         WriteText(d / "x.csv", WideCsv(8000, 3));  // within the limits: two 512 MB covariances
         return "sfa fit --input " + Q(d / "x.csv") + " --output-dim 1 --out " + Q(d / "model");
       },
       1, "slowmark sfa fit: out of memory", {"model"}, 600000},
      {"--max-memory: a predictable peak above the budget is refused before allocating",
       [](const fs::path& d) {
         WriteText(d / "x.csv", WideCsv(2000, 3));  // two 2000 x 2000 covariances and their workspace: 0.13 GB
         return "--max-memory 0.05 sfa fit --input " + Q(d / "x.csv") + " --output-dim 1 --out " + Q(d / "model");
       },
       1, "needs about 0.13 GB, above the memory budget of 0.05 GB (--max-memory)", {"model"}},
      {"--max-memory -1",
       [](const fs::path& d) {
         WriteText(d / "x.csv", WideCsv(3, 3));
         return "--max-memory -1 sfa fit --input " + Q(d / "x.csv") + " --output-dim 1 --out " + Q(d / "model");
       },
       2, "--max-memory: must be a finite number of GB > 0", {"model"}},
  };
}

// §4: ranges, integers, numbers and images.
std::vector<Case> RangeCases() {
  return {
      {"--frame-rate inf is refused before rendering",
       [](const fs::path& d) { return std::string(kSim) + "--frames 3 --frame-rate inf --out " + Q(d / "sim"); }, 2,
       "SimulateOptions.frame_rate: must be finite", {"sim"}},
      InspectCase("frames.csv x = 1e308 (inspect said valid: yes)", "frames.csv", 3,
                   "11,0.2,images/000011.png,1e308,1.75,0.1,1.51,1.76,0.11,front lawn",
                   "frames.csv:3: field 'x': out of range ('1e308'; |x| <= 10000 m"),
      InspectCase("truth.csv x = 1e308", "truth.csv", 2,
                   "10,tag,3,1e308,2.00,8.00,5.50,1",
                   "truth.csv:2: field 'x': out of range"),
      LabelCase("landmarks.json offset 1e308 (label wrote -nan)", "0", "[1e308, 0]",
                 "landmarks.json:2: field 'landmarks[0].offset': out of range"),
      {"labels.csv w = 1e308 (trained a 1e308 view box)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "labels.csv", "frame,landmark,x,y,w,h,source\n10,0,1,2,1e308,4,detector\n");
         return "landmarks train --recording " + Q(r) + " --labels " + Q(d / "labels.csv") + " --out " +
                Q(d / "detector");
       },
       1, "labels.csv:2: field 'w': out of range", {"detector"}},
      InspectCase("frames.csv x = 0x10 (hexadecimal was accepted)", "frames.csv", 2,
                   "10,0,images/000010.png,0x10,2,0,1,2,0,front lawn",
                   "frames.csv:2: field 'x': not a decimal number ('0x10'"),
      InspectCase("unterminated quote in a zone name", "frames.csv", 2,
                   "10,0,images/000010.png,1,2,0,1,2,0,\"front lawn",
                   "frames.csv:2: field 'zone': unterminated quote"),
      LabelCase("landmarks.json id 2^32 (became 0)", "4294967296", "[0, 0]",
                 "field 'landmarks[0].id': must be an integer in 0..2147483647 (got 4294967296)"),
      LabelCase("landmarks.json id 2^63 (became 0)", "9223372036854775808", "[0, 0]",
                 "field 'landmarks[0].id': must be an integer"),
      LabelCase("landmarks.json id 0.5 (became 0)", "0.5", "[0, 0]",
                 "field 'landmarks[0].id': must be an integer in 0..2147483647 (got 0.5)"),
      {"inspect --decode: a truncated JPEG (libjpeg warned; said valid: yes)",
       [](const fs::path& d) {
         SampleRecordingOptions o;
         o.extension = ".jpg";
         WriteSampleRecording(d / "rec", o);
         const std::string jpeg = ReadText(d / "rec" / "images" / "000012.jpg");
         WriteText(d / "rec" / "images" / "000012.jpg", jpeg.substr(0, jpeg.size() / 2));
         return "inspect --decode --recording " + Q(d / "rec");
       },
       1, "frames.csv:4: field 'image': truncated JPEG", {}},
      {"inspect --decode: a 16-bit PNG (reduced to 8 bits without a word)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         cv::Mat deep;
         SampleImage(2, 64, 16).convertTo(deep, CV_16UC3, 256.0);
         cv::imwrite((r / "images" / "000012.png").string(), deep);
         return "inspect --decode --recording " + Q(r);
       },
       1, "frames.csv:4: field 'image': image has 16-bit channels", {}},
  };
}

// §4: model files, estimates and the sfa CSV.
std::vector<Case> ModelAndTableCases() {
  return {
      {"localization model weight -1 (every fused row vanished)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         fs::create_directories(d / "model");
         WriteText(d / "model" / "model.json", LocalizationModelJson(-1));
         return "localize --recording " + Q(r) + " --model " + Q(d / "model") + " --out " + Q(d / "est.csv");
       },
       1, "field 'estimators[0].weight': must be finite and > 0", {"est.csv"}},
      {"NaN inside a model matrix",
       [](const fs::path& d) {
         Eigen::MatrixXd w = Eigen::MatrixXd::Ones(2, 1);
         w(1, 0) = std::numeric_limits<double>::quiet_NaN();
         sfa::LinearSfa(Eigen::VectorXd::Zero(2), w, Eigen::VectorXd::Ones(1), 0).Save(d / "model");
         WriteText(d / "x.csv", "a0,a1\n1,2\n3,4\n");
         return "sfa apply --model " + Q(d / "model") + " --input " + Q(d / "x.csv") + " --out " + Q(d / "y.csv");
       },
       1, "arrays.bin: array 'sfa.", {"y.csv"}},
      {"evaluate: duplicate estimate rows",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "est.csv", EstimatesCsv() + "12,fused,1,2,1,,0\n");
         return "evaluate --recording " + Q(r) + " --estimates " + Q(d / "est.csv") + " --out " +
                Q(d / "metrics.json");
       },
       1, "duplicate estimate: frame 12 already has a 'fused' row", {"metrics.json", "metrics.md"}},
      {"evaluate: the same estimates file twice (coverage read 200 %)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "est.csv", EstimatesCsv());
         return "evaluate --recording " + Q(r) + " --estimates " + Q(d / "est.csv") + " --estimates " +
                Q(d / "est.csv") + " --out " + Q(d / "metrics.json");
       },
       1, "the same estimates file given twice", {"metrics.json", "metrics.md"}},
      {"map --method fourier-sfa --prior binary (the prior was ignored)",
       [](const fs::path& d) {
         return "map --method fourier-sfa --prior binary --recording " + Q(Rec(d)) + " --out " + Q(d / "model");
       },
       2, "--prior binary is built beside the landmarks' estimators", {"model"}},
      {"sfa fit: duplicate column names (the second 'a' aliased the first)",
       [](const fs::path& d) {
         WriteText(d / "x.csv", "a,b,a\n1,2,3\n2,3,1\n3,1,2\n4,2,1\n");
         return "sfa fit --input " + Q(d / "x.csv") + " --output-dim 1 --out " + Q(d / "model");
       },
       1, "x.csv:1: field 'a': duplicate column name (columns 1 and 3)", {"model"}},
  };
}

// §1-§2: outputs are checked before any work, and a failure leaves none.
std::vector<Case> OutputCases() {
  return {
      {"landmarks views --out equal to --recording (deleted the recording)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         return "landmarks views --recording " + Q(r) + " --detector " + Q(d / "det") + " --out " + Q(r);
       },
       2, "landmarks views: --out", {}},
      {"label --coco F --out F (overwrote each other)",
       [](const fs::path& d) {
         const fs::path r = WithAnchors(d);
         WriteText(d / "landmarks.json", LandmarksJson("0", "[0, -2]"));
         return "landmarks label --recording " + Q(r) + " --anchors " + Q(d / "anchors.csv") + " --landmarks " +
                Q(d / "landmarks.json") + " --coco " + Q(d / "F") + " --out " + Q(d / "F");
       },
       2, "are the same path", {"F"}},
      {"label --coco that cannot be written (labels.csv was left behind)",
       [](const fs::path& d) {
         const fs::path r = WithAnchors(d);
         WriteText(d / "landmarks.json", LandmarksJson("0", "[0, 0]"));
         WriteText(d / "file", "a file, not a folder");  // the offset: the region is the tag itself
         return "-q landmarks label --recording " + Q(r) + " --anchors " + Q(d / "anchors.csv") + " --landmarks " +
                Q(d / "landmarks.json") + " --coco " + Q(d / "file" / "coco.json") + " --out " + Q(d / "labels.csv");
       },
       1, "cannot create folder", {"labels.csv", "labels.check.json"}},
      {"detect --sheet x.txt (failed after writing detections.csv)",
       [](const fs::path& d) {
         return "landmarks detect --recording " + Q(Rec(d)) + " --detector " + Q(d / "det") + " --sheet " +
                Q(d / "x.txt") + " --out " + Q(d / "detections.csv");
       },
       2, "an image file must end in .png, .jpg or .jpeg", {"detections.csv", "x.txt"}},
      {"evaluate --scaling F --out F (overwrote each other)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "e.csv", "frame,estimator,x,y\n");
         return "evaluate --recording " + Q(r) + " --estimates " + Q(d / "e.csv") + " --scaling " + Q(d / "F") +
                " --out " + Q(d / "F");
       },
       2, "are the same path", {"F"}},
      {"an existing output file without --force (was silently overwritten)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "anchors.csv", "precious");
         return "anchors --recording " + Q(r) + " --out " + Q(d / "anchors.csv");
       },
       2, "the file exists; nothing was written (--force replaces it)", {}},
      {"define without --append on an existing landmarks.json",
       [](const fs::path& d) {
         const fs::path r = WithAnchors(d);
         WriteText(d / "landmarks.json", "precious");
         return "landmarks define --recording " + Q(r) + " --anchors " + Q(d / "anchors.csv") +
                " --anchor 3 --offset above --out " + Q(d / "landmarks.json");
       },
       2, "--append adds to it", {}},
      {"report --scaling bad.json (left 3 PNGs and no report.md)",
       [](const fs::path& d) {
         const fs::path r = Rec(d);
         WriteText(d / "est.csv", EstimatesCsv());
         WriteText(d / "bad.json", "{\"not\": \"a scaling file\"");
         return "report --recording " + Q(r) + " --estimates " + Q(d / "est.csv") + " --scaling " + Q(d / "bad.json") +
                " --out " + Q(d / "report");
       },
       1, "bad.json", {"report"}},
  };
}

std::vector<Case> Cases() {
  std::vector<Case> all;
  for (auto* group : {ResourceCases, RangeCases, ModelAndTableCases, OutputCases})
    for (Case& c : group()) all.push_back(std::move(c));
  return all;
}

class BadInputTest : public TempDirTest {};

TEST_F(BadInputTest, EveryCaseFailsClearlyAndWritesNothing) {
  const std::vector<Case> cases = Cases();
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.name);
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer reserves terabytes of shadow address space: a `ulimit -v` run cannot start.
    if (c.memory_limit_kb > 0) continue;
#endif
    const fs::path dir = root_ / ("case" + std::to_string(i));
    fs::create_directories(dir);
    const std::string args = c.setup(dir);
    const auto before = Snapshot(dir);
    const CliResult r = RunCase(args, dir, c.memory_limit_kb);
    EXPECT_EQ(r.exit_code, c.exit_code) << "slowmark " << args << "\n" << r.err;
    EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;  // one line, never a raw dump
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << "expected '" << c.fragment << "' in: " << r.err;
    EXPECT_EQ(r.err.find("std::bad_alloc"), std::string::npos) << r.err;
    // A failed command never announces a file: its outputs were rolled back.
    EXPECT_EQ(r.out.find("wrote "), std::string::npos) << r.out;
    for (const std::string& out : c.outputs) EXPECT_FALSE(fs::exists(dir / out)) << out << " was written";
    EXPECT_EQ(Snapshot(dir), before) << "the case's files changed";
  }
}

}  // namespace
}  // namespace slowmark::testing
