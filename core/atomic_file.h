// Atomic writes (docs/design.md §4): write a temporary sibling, then rename over the target, so
// readers never see a half-written file and an interrupted run leaves the old file intact.
//
// Durability: a committed file is fsync()ed before its rename, a committed folder's file system
// is synced (syncfs) before its rename, and the parent folder is fsync()ed after it, so that
// "atomic" also survives a power cut.
//
// One command, one commit (issue 24 §2): while a WriteTransaction is open, WriteFileAtomic and
// AtomicDirectory::Commit do not rename their targets into place; they stage them, and the
// transaction's Commit() moves every staged output in at once, under a lock on each output's
// parent folder. A command that fails (the transaction destroyed without Commit) leaves none of
// its outputs, and the old ones as they were. Writes inside a folder that an AtomicDirectory is
// still building go straight in: that folder is the unit that commits.
#pragma once

#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace slowmark {

// Writes `content` to `path` atomically; creates parent folders. Throws Error on failure.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& content);
// Encodes by extension (.png, .jpg) and writes atomically.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image, int jpeg_quality = 95);
// Reads a whole file; throws Error naming it when missing or unreadable.
std::string ReadFile(const std::filesystem::path& path);
// Is `path` `folder` itself or inside it? Lexical, after making both absolute and normal (a
// trailing separator or "." names the folder itself); links are not resolved.
bool PathWithin(const std::filesystem::path& path, const std::filesystem::path& folder);

// A folder built under a temporary sibling name and renamed into place by Commit().
class AtomicDirectory {
 public:
  AtomicDirectory(const std::filesystem::path& target, bool overwrite);
  ~AtomicDirectory();  // removes the temporary folder unless committed
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;
  const std::filesystem::path& path() const { return temp_; }  // write here
  void Commit();

 private:
  std::filesystem::path target_, temp_;
  bool overwrite_;
  bool redirected_ = false;  // inside an output a transaction has staged already
  bool committed_ = false;
};

// All atomic writes of one command, committed together (see above). At most one is open per
// process; it is not nestable. Thread-safe: workers may write while it is open.
class WriteTransaction {
 public:
  WriteTransaction();
  ~WriteTransaction();  // not committed: every staged output is removed, the old ones stay
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;

  // Moves every staged output into place: locks the parent folders (another process committing
  // to the same folder waits), refuses when one of `must_not_exist` has appeared meanwhile (a
  // concurrent run wrote it), syncs, then per output renames it in (an existing folder is
  // exchanged with the new one in one step, so the path never goes missing), fsyncs the parent
  // folders and deletes the old outputs. Throws Error; on failure the renames done are undone.
  void Commit(const std::vector<std::filesystem::path>& must_not_exist = {});

  // The open transaction, or nullptr.
  static WriteTransaction* Current();

  // Used by the writers above. Redirect maps a path inside an output already staged into that
  // output's temporary, so that a later write lands in what will be committed.
  std::filesystem::path Redirect(const std::filesystem::path& path) const;
  void Stage(const std::filesystem::path& temp, const std::filesystem::path& target);
  void CreatedFolder(const std::filesystem::path& folder);

 private:
  struct Staged {
    std::filesystem::path temp, target;
  };
  mutable std::mutex mutex_;
  std::vector<Staged> staged_;
  std::vector<std::filesystem::path> created_;   // parent folders made for staged outputs
  bool committed_ = false;
};

// Removes `<name>.tmp-<pid>-<n>` siblings of `target` left by runs that were killed (their
// process is gone). Returns how many were removed.
int RemoveStaleTemporaries(const std::filesystem::path& target);

}  // namespace slowmark
