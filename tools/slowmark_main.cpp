// slowmark: the command-line interface. One verb per pipeline stage (docs/design.md §2).
//
// Exit codes: 0 success, 1 failure (bad input, I/O), 2 usage error. Every error is one line
// on stderr; no exception escapes main.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <opencv2/core.hpp>
#include <string>

#include "core/error.h"
#include "core/memory_budget.h"
#include "tools/cli_common.h"

namespace {

// The verb that ran: "slowmark sfa fit" (the parsed subcommand chain), or "slowmark".
std::string Verb(const CLI::App& app) {
  std::string verb = "slowmark";
  const CLI::App* at = &app;
  while (at) {
    const auto chosen = at->get_subcommands();
    at = chosen.empty() ? nullptr : chosen.front();
    if (at) verb += " " + at->get_name();
  }
  return verb;
}

// What to try when a verb runs out of memory.
std::string MemoryAdvice(const std::string& verb) {
  if (verb.rfind("slowmark sfa", 0) == 0)
    return "use fewer input columns, --degree 1, more rows in fewer columns, or a hierarchy (docs/sfa.md)";
  if (verb.rfind("slowmark simulate", 0) == 0) return "use fewer --frames or a smaller --width";
  return "use fewer or smaller inputs (fewer frames, columns or landmarks), or a machine with more memory";
}

// The first line of an exception's text, without OpenCV's or the library's decoration.
std::string FirstLine(const std::string& text) {
  const size_t end = text.find('\n');
  std::string line = text.substr(0, end);
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
  return line.empty() ? "no details" : line;
}

// The flags that apply to every verb, applied once parsing is complete.
struct GlobalFlags {
  bool quiet = false;
  double max_memory_gb = slowmark::DefaultMemoryBudget() / 1e9;
};

void AddGlobalFlags(CLI::App* app, const std::shared_ptr<GlobalFlags>& flags) {
  app->set_version_flag("--version", std::string("slowmark ") + SLOWMARK_VERSION);
  app->require_subcommand(1);
  app->fallthrough();  // global flags (--quiet) may also follow the verb
  app->add_flag("-q,--quiet", flags->quiet, "Print no progress")->configurable(false);
  app->add_option("--max-memory", flags->max_memory_gb,
                  "Refuse work whose predictable memory (SFA covariances and samples, view stacks) exceeds this, GB")
      ->default_str(slowmark::FormatGigabytes(slowmark::DefaultMemoryBudget()) + ": 80 % of this machine's memory")
      ->configurable(false);
  app->parse_complete_callback([flags]() {
    slowmark::cli::SetQuiet(flags->quiet);
    slowmark::SetMemoryBudget(flags->max_memory_gb * 1e9);
  });
}

void AddVerbs(CLI::App* app) {
  slowmark::cli::AddSimulateCommand(*app);
  slowmark::cli::AddDemoCommand(*app);
  slowmark::cli::AddInspectCommand(*app);
  slowmark::cli::AddMapCommand(*app);
  slowmark::cli::AddLocalizeCommand(*app);
  slowmark::cli::AddEvaluateCommand(*app);
  slowmark::cli::AddReportCommand(*app);
  slowmark::cli::AddReprojectCommand(*app);
  slowmark::cli::AddSfaCommand(*app);
  slowmark::cli::AddAnchorsCommand(*app);
  slowmark::cli::AddLandmarksCommand(*app);
  slowmark::cli::AddPosesCommand(*app);
  slowmark::cli::AddImportCommand(*app);
  slowmark::cli::AddExportCommand(*app);
  slowmark::cli::AddZonesCommand(*app);
  // Every verb's output flags, for the test that walks them (hidden from --help).
  app->add_flag_callback("--list-outputs", [app]() {
       std::cout << slowmark::cli::ListOutputs(*app);
       throw CLI::Success();
     })
      ->group("");
}

// Parses and runs the verb; maps every failure to one line on stderr and the exit code.
int ParseAndRun(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return 0;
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
  } catch (const slowmark::InternalError& e) {
    std::cerr << "slowmark: error: " << Verb(app) << ": internal error (a bug in slowmark, please report it): "
              << FirstLine(e.what()) << std::endl;
    return 1;
  } catch (const std::bad_alloc&) {
    const std::string verb = Verb(app);
    std::cerr << "slowmark: error: " << verb << ": out of memory: the input is too large for this machine; "
              << MemoryAdvice(verb) << std::endl;
    return 1;
  } catch (const cv::Exception& e) {
    std::cerr << "slowmark: error: " << Verb(app) << ": image processing failed (OpenCV: "
              << FirstLine(e.err.empty() ? e.what() : e.err) << "); check the input images and options" << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "slowmark: error: " << Verb(app) << ": unexpected failure (" << FirstLine(e.what())
              << "); check the inputs, and report it if they are valid" << std::endl;
    return 1;
  } catch (...) {
    std::cerr << "slowmark: error: " << Verb(app) << ": unknown failure; check the inputs, and report it if they "
              << "are valid" << std::endl;
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "slowmark: visual localization for garden robots from one camera.\n"
      "Learns landmarks with minimal supervision (AprilTag anchors), maps them with\n"
      "hierarchical Slow Feature Analysis and localizes the robot in metres."};
  AddGlobalFlags(&app, std::make_shared<GlobalFlags>());
  AddVerbs(&app);
  return ParseAndRun(app, argc, argv);
}
