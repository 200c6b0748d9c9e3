#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {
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

void EnsureParent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
}

void RenameInto(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    fs::remove_all(from, ec);
    throw Error(to.string() + ": cannot move into place: " + ec.message());
  }
}
}  // namespace

void WriteFileAtomic(const fs::path& path, const std::string& content) {
  EnsureParent(path);
  const fs::path temp = TempSibling(path);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot open for writing");
    out.write(content.data(), std::streamsize(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw Error(path.string() + ": write failed (disk full?)");
    }
  }
  RenameInto(temp, path);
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

AtomicDirectory::AtomicDirectory(const fs::path& target, bool overwrite)
    : target_(WithoutTrailingSeparator(target)),
      temp_(TempSibling(target_)),
      overwrite_(overwrite) {
  std::error_code ec;
  if (fs::exists(target_) && !overwrite_)
    throw Error(target_.string() + ": already exists (use --force to replace it)");
  EnsureParent(temp_);
  fs::create_directories(temp_, ec);
  if (ec) throw Error(temp_.string() + ": cannot create folder: " + ec.message());
}

AtomicDirectory::~AtomicDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void AtomicDirectory::Commit() {
  std::error_code ec;
  if (fs::exists(target_)) {
    if (!overwrite_) throw Error(target_.string() + ": already exists (use --force to replace it)");
    // Move the old folder aside first so that a failure in between keeps one of the two.
    const fs::path old = TempSibling(target_);
    fs::rename(target_, old, ec);
    if (ec) throw Error(target_.string() + ": cannot replace: " + ec.message());
    RenameInto(temp_, target_);
    fs::remove_all(old, ec);
  } else {
    RenameInto(temp_, target_);
  }
  committed_ = true;
}

}  // namespace slowmark
