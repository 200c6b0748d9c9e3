// Atomic writes (DESIGN.md §4): write a temporary sibling, then rename over the target, so
// readers never see a half-written file and an interrupted run leaves the old file intact.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace slowmark {

// Writes `content` to `path` atomically; creates parent folders. Throws Error on failure.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& content);
// Encodes by extension (.png, .jpg) and writes atomically.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image, int jpeg_quality = 95);
// Reads a whole file; throws Error naming it when missing or unreadable.
std::string ReadFile(const std::filesystem::path& path);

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
  bool committed_ = false;
};

}  // namespace slowmark
