#include "tools/cli_common.h"

#include <cctype>
#include <filesystem>
#include <iostream>

#include <map>
#include <memory>
#include <sstream>

#include "core/atomic_file.h"
#include "core/command_outputs.h"
#include "core/error.h"
#include "core/progress.h"

namespace slowmark::cli {
namespace {

struct PathRole {
  bool output = false;
  std::vector<std::string> companions;
};

std::map<const CLI::Option*, PathRole>& Roles() {
  static std::map<const CLI::Option*, PathRole> roles;
  return roles;
}

// "landmarks define": the names from the root's child down to `cmd`.
std::string VerbName(CLI::App* cmd) {
  std::string name;
  for (CLI::App* a = cmd; a != nullptr && a->get_parent() != nullptr; a = a->get_parent())
    name = a->get_name() + (name.empty() ? "" : " " + name);
  return name;
}

// The option's paths as given, or its default when it was not given.
std::vector<std::string> Values(const CLI::Option* o) {
  if (o->count() > 0) return o->results();
  if (!o->get_default_str().empty()) return {o->get_default_str()};
  return {};
}

// The registered path options that belong to `cmd` (its own and its option groups').
std::vector<std::pair<const CLI::Option*, PathRole>> PathOptions(CLI::App* cmd) {
  std::vector<std::pair<const CLI::Option*, PathRole>> out;
  for (const auto& [option, role] : Roles())
    if (cmd->get_option_no_throw(option->get_name()) == option) out.emplace_back(option, role);
  return out;
}

bool Given(CLI::App* cmd, const std::string& flag) {
  const CLI::Option* o = cmd->get_option_no_throw(flag);
  return o != nullptr && o->count() > 0;
}

// The "wrote" lines of the verb that runs (one at a time), printed after its commit.
std::vector<std::string>* pending_wrote = nullptr;

void RunChecked(CLI::App* cmd, const std::function<void()>& run) {
  const bool append = Given(cmd, "--append");
  CommandOutputs paths(VerbName(cmd), Given(cmd, "--force"));
  for (const auto& [option, role] : PathOptions(cmd)) {
    const std::string flag = option->get_name();
    for (const std::string& value : Values(option)) {
      if (!role.output) {
        paths.AddInput(flag, value);
        continue;
      }
      if (append) paths.AddUpdated(flag, value);
      else paths.AddOutput(flag, value);
      for (const std::string& ext : role.companions) {
        std::filesystem::path companion = value;
        companion.replace_extension(ext);
        paths.AddUpdated(flag + " (its " + ext + ")", companion);
      }
    }
  }
  paths.Check();
  const std::vector<std::filesystem::path> must_not_exist = paths.MustNotExist();
  std::vector<std::string> wrote;
  pending_wrote = &wrote;
  struct Reset {
    ~Reset() { pending_wrote = nullptr; }
  } reset;
  WriteTransaction transaction;
  run();
  transaction.Commit(must_not_exist);
  pending_wrote = nullptr;
  for (const std::string& line : wrote) std::cout << line;
  std::cout.flush();
}

}  // namespace

Wrote::~Wrote() {
  if (pending_wrote) pending_wrote->push_back(line_.str());
  else std::cout << line_.str();
}

CLI::Option* Input(CLI::Option* option) {
  Roles()[option] = PathRole{false, {}};
  return option->group("Inputs");
}

CLI::Option* Output(CLI::Option* option, std::vector<std::string> companions) {
  Roles()[option] = PathRole{true, std::move(companions)};
  return option->group("Outputs");
}

void CheckImageOutput(const std::string& flag, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw UsageError(flag + " " + path + ": an image file must end in .png, .jpg or .jpeg; nothing was written");
}

void SetCallback(CLI::App* cmd, std::function<void()> run) {
  bool has_output = false;
  for (const auto& [option, role] : PathOptions(cmd)) has_output |= role.output;
  if (CLI::Option* force = cmd->get_option_no_throw("--force")) {
    force->group("Outputs");
  } else if (has_output) {
    cmd->add_flag("--force", "Replace the outputs if they exist (default: refuse, and write nothing)")
        ->group("Outputs");
  }
  cmd->callback([cmd, run = std::move(run)]() { RunChecked(cmd, run); });
}

std::string ListOutputs(CLI::App& app) {
  std::ostringstream out;
  std::function<void(CLI::App*)> walk = [&](CLI::App* cmd) {
    std::string flags;
    for (const auto& [option, role] : PathOptions(cmd))
      if (role.output) flags += " " + option->get_name();
    if (!flags.empty()) out << VerbName(cmd) << ":" << flags << "\n";
    for (CLI::App* sub : cmd->get_subcommands([](CLI::App* a) { return !a->get_name().empty(); })) walk(sub);
  };
  walk(&app);
  return out.str();
}

void SetQuiet(bool quiet) { DefaultProgressOptions().quiet = quiet; }

}  // namespace slowmark::cli
