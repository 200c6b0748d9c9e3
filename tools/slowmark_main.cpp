// slowmark: the command-line interface. One verb per pipeline stage (DESIGN.md §2).
//
// Exit codes: 0 success, 1 failure (bad input, I/O), 2 usage error. Every error is one line
// on stderr; no exception escapes main.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "core/error.h"
#include "tools/cli_common.h"

int main(int argc, char** argv) {
  CLI::App app{
      "slowmark: visual localization for garden robots from one camera.\n"
      "Learns landmarks with minimal supervision (AprilTag anchors), maps them with\n"
      "hierarchical Slow Feature Analysis and localizes the robot in metres."};
  app.set_version_flag("--version", std::string("slowmark ") + SLOWMARK_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // global flags (--quiet) may also follow the verb
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print no progress")->configurable(false);
  app.parse_complete_callback([&quiet]() { slowmark::cli::SetQuiet(quiet); });

  slowmark::cli::AddSimulateCommand(app);
  slowmark::cli::AddDemoCommand(app);
  slowmark::cli::AddInspectCommand(app);
  slowmark::cli::AddLocalizeCommand(app);
  slowmark::cli::AddReprojectCommand(app);
  slowmark::cli::AddSfaCommand(app);
  slowmark::cli::AddAnchorsCommand(app);
  slowmark::cli::AddLandmarksCommand(app);
  slowmark::cli::AddPosesCommand(app);
  slowmark::cli::AddImportCommand(app);
  slowmark::cli::AddExportCommand(app);
  // Every verb's output flags, for the test that walks them (hidden from --help).
  app.add_flag_callback("--list-outputs", [&app]() {
       std::cout << slowmark::cli::ListOutputs(app);
       throw CLI::Success();
     })
      ->group("");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "slowmark: usage error: " << e.what() << " (see --help)" << std::endl;
    return 2;
  } catch (const slowmark::UsageError& e) {
    std::cerr << "slowmark: usage error: " << e.what() << std::endl;
    return 2;
  } catch (const slowmark::Error& e) {
    std::cerr << "slowmark: error: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "slowmark: error: " << e.what() << std::endl;
    return 1;
  } catch (...) {
    std::cerr << "slowmark: error: unknown failure" << std::endl;
    return 1;
  }
  return 0;
}
