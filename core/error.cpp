#include "core/error.h"

namespace slowmark {

std::string Where(const std::string& file, long line, const std::string& field) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!field.empty()) out += (out.empty() ? "" : ": ") + std::string("field '") + field + "'";
  return out;
}

namespace {
std::string Located(const std::string& file, long line, const std::string& field,
                    const std::string& detail) {
  const std::string where = Where(file, line, field);
  return where.empty() ? detail : where + ": " + detail;
}
}  // namespace

Error::Error(const std::string& file, long line, const std::string& field,
             const std::string& detail)
    : std::runtime_error(Located(file, line, field, detail)),
      file_(file),
      line_(line),
      field_(field),
      detail_(detail) {}

void ThrowAt(const std::string& file, long line, const std::string& field,
             const std::string& message) {
  throw Error(file, line, field, message);
}

namespace internal {
void FailCheck(const char* expr, const char* file, int line, const std::string& msg) {
  std::string text = std::string("internal error (a bug in slowmark): check '") + expr +
                     "' failed at " + file + ":" + std::to_string(line);
  if (!msg.empty()) text += ": " + msg;
  throw InternalError(text);
}
}  // namespace internal

}  // namespace slowmark
