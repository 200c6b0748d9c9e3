// Fuzz target: the array files of the model folders (core/typed_arrays.h).
//   first byte % 2 = 0: ParseTypedArrays (versions 1 and 2), then each array's values
//                       (F32 / I64) and RequireArray;
//                    1: ModelReader::ParseArrays (float64 matrices).
#include <cstdint>

#include "core/error.h"
#include "core/model_folder.h"
#include "core/typed_arrays.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  try {
    if (data[0] % 2 == 0) {
      const auto arrays = ParseTypedArrays(rest, "arrays.bin");
      for (const auto& [name, array] : arrays) {
        if (array.type == "f32") (void)array.F32();
        if (array.type == "i64") (void)array.I64();
        std::vector<long> any(array.shape.size(), -1);
        (void)RequireArray(arrays, name, array.type, any, "arrays.bin");
      }
    } else {
      (void)ModelReader::ParseArrays(rest, "arrays.bin");
    }
  } catch (const Error&) {
  }
  return 0;
}
