// An options struct's fields, each named once (docs/design.md §6, "Options").
//
// An options struct that a model file stores lists its fields in a function beside it,
//   template <typename O, typename F, ForOptions<O, XOptions> = 0> void VisitFields(O& o, F&& f);
// which calls f("name", o.field) for each field in turn. O is XOptions or const XOptions, so the
// one list serves the writer and the reader (landmarks/detector_io.cpp); a nested options struct
// is one field, visited through its own list.
#pragma once

#include <type_traits>

namespace slowmark {

// Enables a VisitFields overload for `Options` and const `Options` only.
template <typename O, typename Options>
using ForOptions = std::enable_if_t<std::is_same_v<std::remove_const_t<O>, Options>, int>;

}  // namespace slowmark
