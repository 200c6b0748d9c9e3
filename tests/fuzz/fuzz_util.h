// Helpers shared by the fuzz targets of tests/fuzz (README.md there).
//
// Why: most readers take a path, not bytes. A target writes the fuzzer's bytes into a scratch
// folder of its own process (one path, reused, so that an input costs a few file writes) and
// calls the real reader on it. Inputs that hold several files (a recording folder, a model
// folder) are split into parts at the separator line "%%" (the bytes "\n%%\n"); the target names
// the part files. In a model manifest, "@fnv:NAME@" and "@bytes:NAME@" are replaced by the
// checksum (FNV-1a-64, 16 hex digits) and the size of the part file NAME, so that mutated
// arrays still pass the checksum and reach the array parser.
//
// Contract: only slowmark::Error (and its UsageError) is an expected outcome of a reader; the
// targets catch nothing else, so any other exception, a crash or a sanitizer report is a finding.
#pragma once
#include <sys/types.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>


namespace slowmark::fuzz {

using Files = std::vector<std::pair<std::string, std::string>>;  // (relative name, bytes)

// $TMPDIR/slowmark_fuzz_<pid>/, created on first use and removed at exit.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("slowmark_fuzz_" + std::to_string(long(getpid())));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

inline void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// Writes `bytes` to ScratchDir()/name and returns the path.
inline std::filesystem::path WriteScratch(const std::string& name, const std::string& bytes) {
  const std::filesystem::path path = ScratchDir() / name;
  WriteBytes(path, bytes);
  return path;
}

// Empties ScratchDir()/name/ and writes each file (sub-folders are created); returns the folder.
inline std::filesystem::path WriteFolder(const std::string& name, const Files& files) {
  const std::filesystem::path dir = ScratchDir() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const auto& [relative, bytes] : files) {
    const std::filesystem::path path = dir / relative;
    std::filesystem::create_directories(path.parent_path());
    WriteBytes(path, bytes);
  }
  return dir;
}

// At most max_parts parts, separated by "\n%%\n"; the last part holds the rest.
inline std::vector<std::string> SplitParts(const std::string& bytes, size_t max_parts) {
  static const std::string kSeparator = "\n%%\n";
  std::vector<std::string> parts;
  size_t begin = 0;
  while (parts.size() + 1 < max_parts) {
    const size_t end = bytes.find(kSeparator, begin);
    if (end == std::string::npos) break;
    parts.push_back(bytes.substr(begin, end - begin));
    begin = end + kSeparator.size();
  }
  parts.push_back(bytes.substr(begin));
  return parts;
}

// FNV-1a-64 of `bytes` as 16 lowercase hex digits, as Fnv1a64Hex (core/checksum.h) writes the
// manifests' checksums; kept here so that the targets of other layers need not link sfa.
inline std::string Fnv1a64Hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= std::uint64_t(static_cast<unsigned char>(c));
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// Replaces "@fnv:NAME@" and "@bytes:NAME@" in `text` by the checksum and size of files' NAME
// (an unknown NAME is left as written).
inline std::string FillChecksums(const std::string& text, const Files& files) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const size_t at = text.find('@', i);
    if (at == std::string::npos) break;
    out.append(text, i, at - i);
    const size_t colon = text.find(':', at);
    const size_t close = colon == std::string::npos ? std::string::npos : text.find('@', colon);
    const std::string kind = colon == std::string::npos ? "" : text.substr(at + 1, colon - at - 1);
    bool replaced = false;
    if (close != std::string::npos && (kind == "fnv" || kind == "bytes")) {
      const std::string name = text.substr(colon + 1, close - colon - 1);
      for (const auto& [relative, bytes] : files)
        if (relative == name) {
          out += kind == "fnv" ? Fnv1a64Hex(bytes) : std::to_string(bytes.size());
          replaced = true;
          break;
        }
    }
    if (replaced) {
      i = close + 1;
    } else {
      out += '@';
      i = at + 1;
    }
  }
  if (i < text.size()) out.append(text, i, std::string::npos);
  return out;
}

// The fuzzer's bytes after the selector byte.
inline std::string Rest(const uint8_t* data, size_t size) {
  return size <= 1 ? std::string() : std::string(reinterpret_cast<const char*>(data) + 1, size - 1);
}

// Called when a property the reader promises fails (e.g. a round trip): a finding.
[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

}  // namespace slowmark::fuzz
