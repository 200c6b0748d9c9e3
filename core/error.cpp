#include "core/error.h"

namespace slowmark {

std::string Where(const std::string& file, long line, const std::string& field) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!field.empty()) out += (out.empty() ? "" : ": ") + std::string("field '") + field + "'";
  return out;
}

void ThrowAt(const std::string& file, long line, const std::string& field,
             const std::string& message) {
  const std::string where = Where(file, line, field);
  throw Error(where.empty() ? message : where + ": " + message);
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
