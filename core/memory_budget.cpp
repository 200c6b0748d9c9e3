#include "core/memory_budget.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"

namespace slowmark {
namespace {
std::atomic<double>& Budget() {
  static std::atomic<double> budget{DefaultMemoryBudget()};
  return budget;
}
}  // namespace

double DefaultMemoryBudget() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 4e9;
  return 0.8 * double(pages) * double(page);
}

double MemoryBudget() { return Budget().load(); }

void SetMemoryBudget(double bytes) {
  if (!(std::isfinite(bytes) && bytes > 0))
    throw UsageError("--max-memory: must be a finite number of GB > 0, got " + FormatNumber(bytes / 1e9));
  Budget().store(bytes);
}

std::string FormatGigabytes(double bytes) {
  std::ostringstream out;
  out.precision(2);
  out << bytes / 1e9 << " GB";
  return out.str();
}

void CheckMemory(double bytes, const std::string& what, const std::string& advice) {
  if (bytes <= MemoryBudget()) return;
  throw Error(what + " needs about " + FormatGigabytes(bytes) + ", above the memory budget of " +
              FormatGigabytes(MemoryBudget()) + " (--max-memory); " + advice);
}

}  // namespace slowmark
