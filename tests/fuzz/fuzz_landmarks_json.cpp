// Fuzz target: ReadLandmarks (landmarks/landmark_spec.h); the whole input is landmarks.json.
// A spec that was read is also placed on an anchor box (LandmarkBox), and what was read must be
// written and read back (LandmarksJson): no writer emits what its reader rejects.
#include <cstdint>

#include "core/error.h"
#include "landmarks/landmark_spec.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::vector<LandmarkSpec> specs;
  try {
    specs = ReadLandmarks(fuzz::WriteScratch("landmarks.json", bytes));
  } catch (const Error&) {
    return 0;
  }
  for (const LandmarkSpec& spec : specs) {
    (void)LandmarkBox(spec, Box{700, 100, 20, 20}, 1440);
    (void)LandmarkBox(spec, Box{10, 10, 5, 5}, 0);
  }
  try {
    const auto again = ReadLandmarks(fuzz::WriteScratch("landmarks_again.json", LandmarksJson(specs)));
    if (again.size() != specs.size()) fuzz::Finding("landmarks.json round trip: count differs");
  } catch (const Error& e) {
    fuzz::Finding(std::string("landmarks.json round trip refused: ") + e.what());
  }
  return 0;
}
