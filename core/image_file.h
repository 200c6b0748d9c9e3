#pragma once
// Image files of a recording (docs/formats.md "Images"): their size from the header alone, and
// a full check that decodes them.
//
// Recordings hold 8-bit colour or grey images, as JPEG or PNG (other formats OpenCV decodes are
// read too). libjpeg decodes a truncated JPEG with a warning and grey rows in place of the
// missing data, and OpenCV reduces a 16-bit PNG to 8 bits without a word; the full check
// refuses both, so that `inspect --decode` finds them before a detector trains on them.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace slowmark {

// Size of an encoded image file, read from its PNG, JPEG or BMP header without decoding
// (other formats are decoded). Size(0, 0) when the file is missing, unreadable or not an image.
cv::Size ImageFileSize(const std::filesystem::path& path);

// Does a JPEG byte string reach its end-of-image marker? Walks the marker segments and the
// entropy-coded scans (bytes after the marker, such as a phone's trailer, are allowed).
bool JpegIsComplete(const std::string& bytes);

// Decodes the file fully; "" when it is a complete 8-bit image of `expected` size, else why not
// in a few words ("truncated JPEG: ...", "16-bit per channel: ...", "image is 64x32 but ...").
std::string ImageFileProblem(const std::filesystem::path& path, const cv::Size& expected);

}  // namespace slowmark
