// slowmark::Error: the one exception type for caller mistakes and bad input.
//
// Contract: every Error names where the problem came from. For input files that is
// the file, the 1-based line and the field ("frames.csv:12: field 'x': not a number").
// The CLI catches Error, prints what() as one line on stderr and exits 1.
// Internal invariants use SLOWMARK_CHECK, which stays on in Release builds and
// throws InternalError (a bug in slowmark, never the user's fault).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace slowmark {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  // An error located in an input file; what() is Where(file, line, field) + ": " + detail.
  Error(const std::string& file, long line, const std::string& field, const std::string& detail);

  // The parts given to the locating constructor (empty / 0 for a plain message). Readers of
  // nested formats use them to add a line number a lower level could not know.
  const std::string& file() const { return file_; }
  long line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  long line_ = 0;
  std::string field_;
  std::string detail_;
};

// Thrown for usage mistakes detected after argument parsing (bad option values);
// the CLI maps it to exit code 2.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message) {}
};

class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

// Builds "file:line: field 'name': message"; line <= 0 and empty field are omitted.
std::string Where(const std::string& file, long line, const std::string& field);

// Throws Error("<file>:<line>: field '<field>': <message>").
[[noreturn]] void ThrowAt(const std::string& file, long line, const std::string& field,
                          const std::string& message);

namespace internal {
[[noreturn]] void FailCheck(const char* expr, const char* file, int line, const std::string& msg);
}  // namespace internal

}  // namespace slowmark

// SLOWMARK_CHECK(cond) << "context";  — an invariant that stays on in Release.
#define SLOWMARK_CHECK(cond)                                                        \
  if (cond) {                                                                       \
  } else                                                                            \
    ::slowmark::internal::CheckMessage(#cond, __FILE__, __LINE__).stream()

namespace slowmark::internal {
class CheckMessage {
 public:
  CheckMessage(const char* expr, const char* file, int line)
      : expr_(expr), file_(file), line_(line) {}
  [[noreturn]] ~CheckMessage() noexcept(false) { FailCheck(expr_, file_, line_, stream_.str()); }
  std::ostringstream& stream() { return stream_; }

 private:
  const char* expr_;
  const char* file_;
  int line_;
  std::ostringstream stream_;
};
}  // namespace slowmark::internal
