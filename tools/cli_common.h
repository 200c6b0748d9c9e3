// Shared pieces of the slowmark CLI: verb registration and small argument helpers.
//
// Each verb (or a close pair, or a group such as `landmarks`) lives in its own
// tools/cli_<verb>.cpp, in one shape: a <Verb>Args struct that the options fill, a
// Run<Verb>(args) that does the work, and one Add<Verb>Command() that attaches the CLI11
// subcommand, declares its options and sets Run<Verb> as its callback. Callbacks throw
// slowmark::Error (exit 1) or slowmark::UsageError (exit 2); slowmark_main.cpp turns them
// into one line on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace slowmark::cli {

void AddSimulateCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddInspectCommand(CLI::App& app);
void AddMapCommand(CLI::App& app);       // tools/cli_map.cpp
void AddLocalizeCommand(CLI::App& app);  // tools/cli_localize.cpp
void AddEvaluateCommand(CLI::App& app);  // tools/cli_evaluate.cpp
void AddReportCommand(CLI::App& app);    // tools/cli_report.cpp
void AddReprojectCommand(CLI::App& app);
void AddSfaCommand(CLI::App& app);
void AddAnchorsCommand(CLI::App& app);
void AddLandmarksCommand(CLI::App& app);
void AddPosesCommand(CLI::App& app);   // tools/cli_poses.cpp
void AddImportCommand(CLI::App& app);  // tools/cli_import.cpp
void AddExportCommand(CLI::App& app);  // tools/cli_export.cpp
void AddZonesCommand(CLI::App& app);   // tools/cli_zones.cpp
// The verbs of the landmarks group (tools/cli_landmarks.cpp), each attached to it:
void AddLandmarksDefineCommand(CLI::App* landmarks_group);   // tools/cli_landmarks_define.cpp
void AddLandmarksLabelCommand(CLI::App* landmarks_group);    // tools/cli_landmarks_label.cpp
void AddLandmarksTrainCommand(CLI::App* landmarks_group);    // tools/cli_landmarks_train.cpp
void AddLandmarksDetectCommands(CLI::App* landmarks_group);  // detect, views: tools/cli_landmarks_detect.cpp
void AddLandmarksCheckCommand(CLI::App* landmarks_group);    // tools/cli_landmarks_check.cpp

// Every verb declares the paths it reads and writes (core/command_outputs.h, issue 24):
//   Input(cmd->add_option("--recording", ...))   help section "Inputs"
//   Output(cmd->add_option("--out", ...))        help section "Outputs"; `companions` are the
//       files written beside it, named by replacing its extension (".md" for metrics.json)
// and sets its work with SetCallback(cmd, run) instead of cmd->callback(run). Before `run`
// starts, the outputs are checked (not an input, not each other, not existing unless --force;
// --append makes every output also an input); `run` then writes inside a WriteTransaction
// (core/atomic_file.h), and all of its outputs are moved into place together when it returns.
// SetCallback adds --force to a verb with outputs that has none.
CLI::Option* Input(CLI::Option* option);
CLI::Option* Output(CLI::Option* option, std::vector<std::string> companions = {});
// An output that is one image: its name must end in .png, .jpg or .jpeg. Call it first in the
// verb's run (after the outputs' checks, before any work): UsageError (exit 2) naming the flag.
void CheckImageOutput(const std::string& flag, const std::string& path);
void SetCallback(CLI::App* cmd, std::function<void()> run);

// A "wrote ..." line (give it its "\n"): inside a verb's run it is printed once the outputs are in
// place, after the transaction commits, and dropped when a later failure rolls them back, so no
// line announces a file that is not there. Outside a verb it is printed at once.
//   Wrote() << "wrote " << path << ": " << n << " labels\n";
class Wrote {
 public:
  Wrote() = default;
  Wrote(const Wrote&) = delete;
  Wrote& operator=(const Wrote&) = delete;
  ~Wrote();
  template <class T>
  Wrote& operator<<(const T& value) {
    line_ << value;
    return *this;
  }

 private:
  std::ostringstream line_;
};

// The verbs with outputs and their output flags, one line each ("landmarks label: --out --yolo
// --coco"), for the test that walks every verb's outputs (`slowmark --list-outputs`).
std::string ListOutputs(CLI::App& app);

// Applies the global --quiet flag to DefaultProgressOptions().
void SetQuiet(bool quiet);

}  // namespace slowmark::cli
