// The paths one command reads and writes, checked before it starts (issue 24 §1: no command
// destroys data). The CLI declares each verb's inputs and outputs here; Check() refuses:
//   - an output that is one of the inputs, or a folder that holds one (replacing it would
//     destroy the input): `landmarks views --out REC --recording REC`;
//   - two outputs on the same path, or one inside the other (`label --coco F --out F`);
//   - an output that exists, unless --force (the same rule for files and folders), except an
//     output that is also read and extended (`define --append`).
// Paths compare after symbolic links are resolved, so two spellings of one place are one path.
// Check() also removes the temporaries that killed runs left beside each output
// (core/atomic_file.h RemoveStaleTemporaries).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace slowmark {

class CommandOutputs {
 public:
  // `verb` names the command in messages ("landmarks views"); `force` allows replacing.
  CommandOutputs(std::string verb, bool force);

  // `flag` is how the user gave the path ("--recording"), for the messages.
  void AddInput(const std::string& flag, const std::filesystem::path& path);
  void AddOutput(const std::string& flag, const std::filesystem::path& path);
  // An output that is also read, and may exist without --force (`define --append --out F`).
  void AddUpdated(const std::string& flag, const std::filesystem::path& path);

  // Throws UsageError (exit 2) naming the flags and paths; nothing has been written then.
  void Check() const;

  // The outputs that did not exist at Check() and are not to be replaced: a transaction's
  // commit refuses when one of them has appeared meanwhile (a concurrent run).
  std::vector<std::filesystem::path> MustNotExist() const;

 private:
  struct Entry {
    std::string flag;
    std::filesystem::path path;    // as given
    std::filesystem::path canonical;  // absolute, links resolved where they exist
    bool updated = false;
  };
  static Entry MakeEntry(const std::string& flag, const std::filesystem::path& path, bool updated);
  std::string verb_;
  bool force_;
  std::vector<Entry> inputs_, outputs_;
};

// PathWithin (is `path` `folder` or inside it?) is core/atomic_file.h's.

}  // namespace slowmark
