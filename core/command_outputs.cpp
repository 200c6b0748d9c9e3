#include "core/command_outputs.h"

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace slowmark {

CommandOutputs::CommandOutputs(std::string verb, bool force) : verb_(std::move(verb)), force_(force) {}

CommandOutputs::Entry CommandOutputs::MakeEntry(const std::string& flag, const fs::path& path, bool updated) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) canonical = fs::absolute(path).lexically_normal();
  // weakly_canonical keeps a trailing separator of a folder given as "out/": drop it.
  if (!canonical.has_filename() && canonical.has_parent_path()) canonical = canonical.parent_path();
  return {flag, path, canonical, updated};
}

void CommandOutputs::AddInput(const std::string& flag, const fs::path& path) {
  if (!path.empty()) inputs_.push_back(MakeEntry(flag, path, false));
}

void CommandOutputs::AddOutput(const std::string& flag, const fs::path& path) {
  if (!path.empty()) outputs_.push_back(MakeEntry(flag, path, false));
}

void CommandOutputs::AddUpdated(const std::string& flag, const fs::path& path) {
  if (!path.empty()) outputs_.push_back(MakeEntry(flag, path, true));
}

void CommandOutputs::Check() const {
  const std::string head = verb_ + ": ";
  for (const Entry& out : outputs_) {
    for (const Entry& in : inputs_) {
      if (out.updated && in.canonical == out.canonical) continue;
      if (PathWithin(in.canonical, out.canonical))
        throw UsageError(head + out.flag + " " + out.path.string() +
                         (in.canonical == out.canonical ? " is the input " : " holds the input ") + in.flag + " " +
                         in.path.string() + ": writing it would destroy the input; choose another " + out.flag);
    }
  }
  for (size_t i = 0; i < outputs_.size(); ++i)
    for (size_t j = i + 1; j < outputs_.size(); ++j) {
      const Entry &a = outputs_[i], &b = outputs_[j];
      if (PathWithin(a.canonical, b.canonical) || PathWithin(b.canonical, a.canonical))
        throw UsageError(head + a.flag + " " + a.path.string() + " and " + b.flag + " " + b.path.string() +
                         (a.canonical == b.canonical ? " are the same path" : " lie one inside the other") +
                         ": one would overwrite the other; give each its own place");
    }
  for (const Entry& out : outputs_) {
    RemoveStaleTemporaries(out.canonical);
    std::error_code ec;
    if (out.updated || force_ || !fs::exists(fs::symlink_status(out.path, ec))) continue;
    throw UsageError(head + out.flag + " " + out.path.string() + ": " +
                     (fs::is_directory(out.path, ec) ? "the folder" : "the file") +
                     " exists; nothing was written (--force replaces it" +
                     (verb_ == "landmarks define" ? ", --append adds to it)" : ")"));
  }
}

std::vector<fs::path> CommandOutputs::MustNotExist() const {
  std::vector<fs::path> out;
  if (force_) return out;
  for (const Entry& e : outputs_) {
    std::error_code ec;
    if (!e.updated && !fs::exists(fs::symlink_status(e.path, ec))) out.push_back(e.path);
  }
  return out;
}

}  // namespace slowmark
