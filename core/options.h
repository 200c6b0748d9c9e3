// The Options/Check() pattern (docs/design.md §6).
//
// Every Options struct has defaults in the struct, a one-line doc with units per field,
// and a `void Check() const` that the consumer calls first. Check() throws UsageError
// naming the struct and field, e.g. "SfaOptions.output_dim: must be >= 1 (got 0)".
#pragma once

#include <sstream>
#include <string>

#include "core/error.h"

namespace slowmark {

// Throws UsageError("<owner>.<field>: <requirement> (got <value>)") unless `ok`.
template <typename T>
void CheckOption(bool ok, const char* owner, const char* field, const char* requirement,
                 const T& value) {
  if (ok) return;
  std::ostringstream out;
  out << owner << "." << field << ": " << requirement << " (got " << value << ")";
  throw UsageError(out.str());
}

}  // namespace slowmark
