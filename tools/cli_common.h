// Shared pieces of the slowmark CLI: verb registration and small argument helpers.
//
// Each verb group lives in its own tools/cli_<group>.cpp and exposes one Add<Group>Command()
// that attaches a CLI11 subcommand whose callback does the work. Callbacks throw
// slowmark::Error (exit 1) or slowmark::UsageError (exit 2); slowmark_main.cpp turns them
// into one line on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace slowmark::cli {

void AddSimulateCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddInspectCommand(CLI::App& app);
void AddLocalizeCommand(CLI::App& app);
void AddReprojectCommand(CLI::App& app);
void AddSfaCommand(CLI::App& app);
void AddAnchorsCommand(CLI::App& app);
void AddLandmarksCommand(CLI::App& app);
void AddPosesCommand(CLI::App& app);   // tools/cli_poses.cpp
void AddImportCommand(CLI::App& app);  // tools/cli_import.cpp
void AddExportCommand(CLI::App& app);  // tools/cli_export.cpp
// `landmarks check` (tools/cli_landmarks_check.cpp), attached to the landmarks group.
void AddLandmarksCheckCommand(CLI::App* landmarks_group);

// Applies the global --quiet flag to DefaultProgressOptions().
void SetQuiet(bool quiet);

}  // namespace slowmark::cli
