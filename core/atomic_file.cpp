#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

std::atomic<WriteTransaction*> g_current{nullptr};

// The temporaries of the AtomicDirectory objects alive in this process: writes inside them are
// neither synced one by one nor staged (the folder's commit covers them).
std::mutex g_building_mutex;
std::vector<std::filesystem::path> g_building;

std::string ErrnoText(int error) { return std::strerror(error); }

// A name unique to this process and call: "<name>.tmp-<pid>-<counter>".
fs::path TempSibling(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  std::ostringstream name;
  name << path.filename().string() << ".tmp-" << getpid() << "-" << counter++;
  return path.parent_path() / name.str();
}

// "out/" and "out/." name the folder "out": strip what would make filename() empty.
fs::path WithoutTrailingSeparator(const fs::path& path) {
  fs::path p = path.lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

fs::path AbsoluteNormal(const fs::path& p) { return fs::absolute(WithoutTrailingSeparator(p)).lexically_normal(); }

// Strictly inside `folder`, not the folder itself.
bool Inside(const fs::path& path, const fs::path& folder) {
  return PathWithin(path, folder) && AbsoluteNormal(path) != AbsoluteNormal(folder);
}

bool InsideBuildingFolder(const fs::path& path) {
  std::lock_guard<std::mutex> lock(g_building_mutex);
  for (const fs::path& b : g_building)
    if (Inside(path, b)) return true;
  return false;
}

void BeginFolder(const fs::path& temp) {
  std::lock_guard<std::mutex> lock(g_building_mutex);
  g_building.push_back(temp);
}

void EndFolder(const fs::path& temp) {
  std::lock_guard<std::mutex> lock(g_building_mutex);
  g_building.erase(std::remove(g_building.begin(), g_building.end(), temp), g_building.end());
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

// Creates the parent folders; returns the topmost folder that did not exist (empty if none).
fs::path EnsureParent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return {};
  fs::path top;
  for (fs::path p = parent; !p.empty() && !Exists(p); p = p.parent_path()) {
    top = p;
    if (p == p.parent_path()) break;
  }
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
  return top;
}

// fsync of a file or folder; file systems that cannot (EINVAL) are accepted.
void Fsync(const fs::path& path, bool folder) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (folder ? O_DIRECTORY : 0));
  if (fd < 0) return;
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int e = errno;
    ::close(fd);
    throw Error(path.string() + ": cannot sync to disk: " + ErrnoText(e));
  }
  ::close(fd);
}

void FsyncParent(const fs::path& path) {
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  Fsync(parent, true);
}

// Flushes the file system holding `path` (everything written into a folder before its rename).
void SyncFileSystem(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::syncfs(fd);
  ::close(fd);
}

// Renames `from` onto `to`. When `to` exists the two are exchanged in one step (renameat2
// RENAME_EXCHANGE), so `to` never goes missing, and `from` then holds the old one: returns true.
// On file systems without the exchange, the old one is moved aside first (its name returned in
// *aside).
bool MoveIntoPlace(const fs::path& from, const fs::path& to, fs::path* aside) {
  aside->clear();
  if (!Exists(to)) {
    if (::rename(from.c_str(), to.c_str()) != 0)
      throw Error(to.string() + ": cannot move into place: " + ErrnoText(errno));
    return false;
  }
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
    throw Error(to.string() + ": cannot replace: " + ErrnoText(errno));
  const fs::path old = TempSibling(to);
  if (::rename(to.c_str(), old.c_str()) != 0) throw Error(to.string() + ": cannot replace: " + ErrnoText(errno));
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int e = errno;
    ::rename(old.c_str(), to.c_str());
    throw Error(to.string() + ": cannot move into place: " + ErrnoText(e));
  }
  *aside = old;
  return false;
}

void RemoveQuietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

// Removes `top` and the folders below it when they hold no file.
bool RemoveEmptyFolders(const fs::path& top) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(top, ec))) return false;
  bool empty = true;
  for (const fs::directory_entry& e : fs::directory_iterator(top, ec))
    if (!RemoveEmptyFolders(e.path())) empty = false;
  if (empty) fs::remove(top, ec);
  return empty;
}

// Writes `content` to a new file at `temp`; `sync` fsyncs it.
void WriteNewFile(const fs::path& temp, const fs::path& shown, const std::string& content, bool sync) {
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(shown.string() + ": cannot open for writing: " + ErrnoText(errno));
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      throw Error(shown.string() + ": write failed: " + ErrnoText(e));
    }
    done += size_t(n);
  }
  if (sync && ::fsync(fd) != 0 && errno != EINVAL) {
    const int e = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    throw Error(shown.string() + ": cannot sync to disk: " + ErrnoText(e));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    throw Error(shown.string() + ": write failed: " + ErrnoText(e));
  }
}

// Is `pid` a live process? (kill with signal 0; EPERM means it lives under another user.)
bool ProcessAlive(long pid) { return pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM); }

// The pid in "<name>.tmp-<pid>-<n>", or -1 when `entry` is not a temporary of `name`.
long TemporaryPid(const std::string& entry, const std::string& name) {
  const std::string prefix = name + ".tmp-";
  if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string rest = entry.substr(prefix.size());
  const size_t dash = rest.find('-');
  if (dash == 0 || dash == std::string::npos || dash + 1 == rest.size()) return -1;
  for (size_t i = 0; i < rest.size(); ++i)
    if (i != dash && !std::isdigit(static_cast<unsigned char>(rest[i]))) return -1;
  return std::stol(rest.substr(0, dash));
}

}  // namespace

bool PathWithin(const fs::path& path, const fs::path& folder) {
  const fs::path p = AbsoluteNormal(path), f = AbsoluteNormal(folder);
  auto pi = p.begin();
  for (auto fi = f.begin(); fi != f.end(); ++fi, ++pi)
    if (pi == p.end() || *pi != *fi) return false;
  return true;
}

void WriteFileAtomic(const fs::path& given, const std::string& content) {
  fs::path path = WithoutTrailingSeparator(given);
  bool inside = InsideBuildingFolder(path);
  WriteTransaction* tx = inside ? nullptr : WriteTransaction::Current();
  if (tx) {  // into an output already staged: into its temporary, which commits as a whole
    const fs::path redirected = tx->Redirect(path);
    if (redirected != path) path = redirected, inside = true, tx = nullptr;
  }
  const fs::path created = EnsureParent(path);
  const fs::path temp = TempSibling(path);
  if (tx) {  // staged: the transaction's commit syncs and renames
    WriteNewFile(temp, path, content, false);
    if (!created.empty()) tx->CreatedFolder(created);
    tx->Stage(temp, path);
    return;
  }
  WriteNewFile(temp, path, content, !inside);
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    throw Error(path.string() + ": cannot move into place: " + ErrnoText(e));
  }
  if (!inside) FsyncParent(path);
}

void WriteImageAtomic(const fs::path& path, const cv::Mat& image, int jpeg_quality) {
  std::vector<int> params;
  const std::string ext = path.extension().string();
  if (ext == ".jpg" || ext == ".jpeg") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, bytes, params);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot encode image: " + e.what());
  }
  if (!ok) throw Error(path.string() + ": cannot encode image as '" + ext + "'");
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open (missing or unreadable)");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path.string() + ": read failed");
  return s.str();
}

namespace {
// The folder's target; inside an output already staged, the place in that output's temporary.
fs::path DirectoryTarget(const fs::path& target, bool* redirected) {
  const fs::path t = WithoutTrailingSeparator(target);
  WriteTransaction* tx = InsideBuildingFolder(t) ? nullptr : WriteTransaction::Current();
  const fs::path r = tx ? tx->Redirect(t) : t;
  *redirected = r != t;
  return r;
}
}  // namespace

AtomicDirectory::AtomicDirectory(const fs::path& target, bool overwrite)
    : overwrite_(overwrite) {
  target_ = DirectoryTarget(target, &redirected_);
  temp_ = TempSibling(target_);
  std::error_code ec;
  if (Exists(target_) && !overwrite_)
    throw Error(target_.string() + ": already exists (use --force to replace it)");
  const bool inside = redirected_ || InsideBuildingFolder(target_);
  const fs::path created = EnsureParent(temp_);
  fs::create_directories(temp_, ec);
  if (ec) throw Error(temp_.string() + ": cannot create folder: " + ec.message());
  WriteTransaction* tx = WriteTransaction::Current();
  if (tx && !inside && !created.empty()) tx->CreatedFolder(created);
  BeginFolder(temp_);
}

AtomicDirectory::~AtomicDirectory() {
  if (committed_) return;
  EndFolder(temp_);
  RemoveQuietly(temp_);
}

void AtomicDirectory::Commit() {
  if (Exists(target_) && !overwrite_) throw Error(target_.string() + ": already exists (use --force to replace it)");
  EndFolder(temp_);
  const bool inside = redirected_ || InsideBuildingFolder(target_);  // in a folder that commits whole
  WriteTransaction* tx = inside ? nullptr : WriteTransaction::Current();
  if (tx) {
    tx->Stage(temp_, target_);
    committed_ = true;
    return;
  }
  if (!inside) SyncFileSystem(temp_);
  fs::path aside;
  const bool exchanged = MoveIntoPlace(temp_, target_, &aside);
  committed_ = true;
  if (!inside) FsyncParent(target_);
  RemoveQuietly(exchanged ? temp_ : aside);
}

// ---------------------------------------------------------------------------------------
WriteTransaction::WriteTransaction() {
  WriteTransaction* expected = nullptr;
  if (!g_current.compare_exchange_strong(expected, this))
    throw InternalError("WriteTransaction: one is already open in this process");
}

WriteTransaction::~WriteTransaction() {
  g_current.store(nullptr);
  if (committed_) return;
  for (const Staged& s : staged_) RemoveQuietly(s.temp);
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) RemoveEmptyFolders(*it);
}

WriteTransaction* WriteTransaction::Current() { return g_current.load(); }

fs::path WriteTransaction::Redirect(const fs::path& path) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Staged& s : staged_)
    if (Inside(path, s.target)) return s.temp / AbsoluteNormal(path).lexically_relative(AbsoluteNormal(s.target));
  return path;
}

void WriteTransaction::Stage(const fs::path& temp, const fs::path& target) {
  std::lock_guard<std::mutex> lock(mutex_);
  SLOWMARK_CHECK(!committed_) << "WriteTransaction: a write after Commit";
  const fs::path key = AbsoluteNormal(target);
  for (Staged& s : staged_)
    if (AbsoluteNormal(s.target) == key) {  // written again: the later one wins
      RemoveQuietly(s.temp);
      s.temp = temp;
      return;
    }
  staged_.push_back({temp, target});
}

void WriteTransaction::CreatedFolder(const fs::path& folder) {
  std::lock_guard<std::mutex> lock(mutex_);
  created_.push_back(folder);
}

namespace {
// Exclusive flock()s on folders, released on destruction.
class FolderLocks {
 public:
  explicit FolderLocks(const std::set<fs::path>& folders) {
    for (const fs::path& f : folders) {  // std::set: always the same order, no deadlock
      const int fd = ::open(f.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (fd < 0) throw Error(f.string() + ": cannot open the folder to commit into: " + ErrnoText(errno));
      fds_.push_back(fd);
      while (::flock(fd, LOCK_EX) != 0)
        if (errno != EINTR) throw Error(f.string() + ": cannot lock the folder: " + ErrnoText(errno));
    }
  }
  ~FolderLocks() {
    for (int fd : fds_) ::close(fd);
  }
  const std::vector<int>& fds() const { return fds_; }

 private:
  std::vector<int> fds_;
};
}  // namespace

void WriteTransaction::Commit(const std::vector<fs::path>& must_not_exist) {
  std::lock_guard<std::mutex> lock(mutex_);
  SLOWMARK_CHECK(!committed_) << "WriteTransaction::Commit called twice";
  std::set<fs::path> parents;
  for (const Staged& s : staged_) parents.insert(AbsoluteNormal(s.target).parent_path());
  FolderLocks locks(parents);
  const auto made_here = [this](const fs::path& p) {  // a folder made for this run's own outputs
    for (const fs::path& c : created_)
      if (PathWithin(p, c)) return true;
    return false;
  };
  for (const fs::path& p : must_not_exist)
    if (Exists(p) && !made_here(p))
      throw Error(p.string() + ": another run wrote it while this one worked; nothing of this run was moved in "
                               "(use --force to replace it)");
  std::set<dev_t> synced;
  for (int fd : locks.fds()) {
    struct stat st;
    if (::fstat(fd, &st) == 0 && synced.insert(st.st_dev).second) ::syncfs(fd);
  }
  struct Done {
    size_t index;
    bool exchanged;
    fs::path aside;
  };
  std::vector<Done> done;
  try {
    for (size_t i = 0; i < staged_.size(); ++i) {
      fs::path aside;
      const bool exchanged = MoveIntoPlace(staged_[i].temp, staged_[i].target, &aside);
      done.push_back({i, exchanged, aside});
    }
  } catch (...) {
    for (auto it = done.rbegin(); it != done.rend(); ++it) {  // undo: the old outputs back
      const Staged& s = staged_[it->index];
      if (it->exchanged)
        ::renameat2(AT_FDCWD, s.temp.c_str(), AT_FDCWD, s.target.c_str(), RENAME_EXCHANGE);
      else if (!it->aside.empty())
        ::rename(s.target.c_str(), s.temp.c_str()), ::rename(it->aside.c_str(), s.target.c_str());
      else
        ::rename(s.target.c_str(), s.temp.c_str());
    }
    throw;
  }
  for (int fd : locks.fds()) ::fsync(fd);
  committed_ = true;
  for (const Done& d : done) RemoveQuietly(d.exchanged ? staged_[d.index].temp : d.aside);
}

int RemoveStaleTemporaries(const fs::path& target) {
  const fs::path t = WithoutTrailingSeparator(target);
  const fs::path parent = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  const std::string name = t.filename().string();
  std::error_code ec;
  if (name.empty() || !fs::is_directory(parent, ec)) return 0;
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const long pid = TemporaryPid(e.path().filename().string(), name);
    if (pid > 0 && !ProcessAlive(pid)) stale.push_back(e.path());
  }
  for (const fs::path& p : stale) RemoveQuietly(p);
  return int(stale.size());
}

}  // namespace slowmark
