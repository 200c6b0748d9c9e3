// Fuzz target: the per-frame tables of the pipeline.
//   first byte % 4 = 0: ReadAnchors (anchors/anchors_csv.h), the rest is anchors.csv;
//                    1: ReadLabels (landmarks/labels.h), labels.csv;
//                    2: ReadDetections (landmarks/detections.h), detections.csv;
//                    3: ReadEstimates + CheckUniqueEstimates (localize/estimates.h), estimates.csv.
#include <cstdint>

#include "anchors/anchors_csv.h"
#include "core/error.h"
#include "landmarks/detections.h"
#include "landmarks/labels.h"
#include "localize/estimates.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  try {
    switch (data[0] % 4) {
      case 0:
        (void)ReadAnchors(fuzz::WriteScratch("anchors.csv", rest));
        break;
      case 1:
        (void)ReadLabels(fuzz::WriteScratch("labels.csv", rest));
        break;
      case 2:
        (void)ReadDetections(fuzz::WriteScratch("detections.csv", rest));
        break;
      default: {
        const auto rows = ReadEstimates(fuzz::WriteScratch("estimates.csv", rest));
        CheckUniqueEstimates(rows, "estimates.csv");
        break;
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
