#include "core/image_file.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <optional>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

// Size from a PNG or JPEG header without decoding; nullopt when the bytes are neither.
// Throws nothing; a malformed header of a known type gives Size(0, 0).
std::optional<cv::Size> HeaderImageSize(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {};
  if (!in.read(reinterpret_cast<char*>(b), 24)) return cv::Size(0, 0);
  const auto be16 = [](const unsigned char* p) { return int(p[0]) << 8 | int(p[1]); };
  const auto be32 = [](const unsigned char* p) {
    return int(uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]);
  };
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::equal(kPng, kPng + 8, b)) {
    if (std::string(reinterpret_cast<char*>(b + 12), 4) != "IHDR") return cv::Size(0, 0);
    return cv::Size(be32(b + 16), be32(b + 20));
  }
  if (b[0] == 'B' && b[1] == 'M') {  // BMP: BITMAPINFOHEADER width, height (may be negative)
    const auto le32 = [](const unsigned char* p) {
      return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 |
                     uint32_t(p[3]) << 24);
    };
    unsigned char d[8];
    in.clear();
    in.seekg(18);
    if (!in.read(reinterpret_cast<char*>(d), 8)) return cv::Size(0, 0);
    const int32_t w = le32(d), h = le32(d + 4);
    if (w <= 0 || h == 0 || h == INT32_MIN) return cv::Size(0, 0);
    return cv::Size(w, h < 0 ? -h : h);
  }
  if (b[0] != 0xFF || b[1] != 0xD8) return std::nullopt;
  // JPEG: walk the marker segments up to a start-of-frame marker.
  in.clear();
  in.seekg(2);
  unsigned char m[9];
  while (in.read(reinterpret_cast<char*>(m), 4)) {
    if (m[0] != 0xFF) return cv::Size(0, 0);
    const int marker = m[1];
    const int length = be16(m + 2);
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      if (!in.read(reinterpret_cast<char*>(m), 5)) return cv::Size(0, 0);
      return cv::Size(be16(m + 3), be16(m + 1));
    }
    if (length < 2) return cv::Size(0, 0);
    in.seekg(length - 2, std::ios::cur);
  }
  return cv::Size(0, 0);
}

std::string SizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

bool IsJpeg(const std::string& b) { return b.size() >= 2 && uint8_t(b[0]) == 0xFF && uint8_t(b[1]) == 0xD8; }

// Skips the entropy-coded data of a scan that starts at `i`: byte stuffing (FF 00), restart
// markers (FF D0..D7) and fill bytes (FF FF) are data; returns the index of the next marker.
size_t SkipScan(const std::string& b, size_t i) {
  while (i + 1 < b.size()) {
    if (uint8_t(b[i]) != 0xFF) {
      ++i;
      continue;
    }
    const uint8_t next = uint8_t(b[i + 1]);
    if (next == 0x00 || (next >= 0xD0 && next <= 0xD7)) i += 2;
    else if (next == 0xFF) i += 1;
    else return i;
  }
  return b.size();
}
}  // namespace

cv::Size ImageFileSize(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return cv::Size(0, 0);
  if (const std::optional<cv::Size> size = HeaderImageSize(path)) return *size;
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  return image.empty() ? cv::Size(0, 0) : image.size();
}

bool JpegIsComplete(const std::string& b) {
  if (!IsJpeg(b)) return false;
  size_t i = 2;
  while (i + 1 < b.size()) {
    if (uint8_t(b[i]) != 0xFF) return false;  // a marker was expected here
    const uint8_t marker = uint8_t(b[i + 1]);
    if (marker == 0xFF) {  // fill byte before a marker
      ++i;
      continue;
    }
    if (marker == 0xD9) return true;  // end of image
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // markers without a length
      i += 2;
      continue;
    }
    if (i + 3 >= b.size()) return false;
    const size_t length = size_t(uint8_t(b[i + 2])) << 8 | uint8_t(b[i + 3]);
    if (length < 2) return false;
    i += 2 + length;
    if (marker == 0xDA) i = SkipScan(b, i);  // start of scan: entropy-coded data follows
  }
  return false;
}

std::string ImageFileProblem(const fs::path& path, const cv::Size& expected) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "image missing";
  std::string bytes;
  try {
    bytes = ReadFile(path);
  } catch (const std::exception&) {
    return "image unreadable";
  }
  if (bytes.size() > (size_t(1) << 30)) return "image file larger than 1 GiB";
  if (IsJpeg(bytes) && !JpegIsComplete(bytes))
    return "truncated JPEG: the file ends before its end-of-image marker";
  const cv::Mat image = cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8U, bytes.data()), cv::IMREAD_UNCHANGED);
  if (image.empty()) return "image cannot be decoded (corrupt or not an image)";
  if (image.depth() != CV_8U)
    return std::string("image has ") + (image.depth() == CV_16U ? "16-bit" : "non-8-bit") +
           " channels; recordings hold 8-bit images (convert it, e.g. with OpenCV or ImageMagick)";
  if (image.size() != expected)
    return "image is " + SizeText(image.size()) + " but recording.json's camera is " + SizeText(expected);
  return "";
}

}  // namespace slowmark
