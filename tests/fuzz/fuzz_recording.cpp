// Fuzz target: the recording readers (core/recording.h, core/truth.h).
//   first byte % 3 = 0: ReadRecordingInfo, the rest is recording.json;
//                    1: ReadRecording (images not opened), the rest is the parts
//                       recording.json %% frames.csv [%% truth.csv];
//                    2: ReadTruth, the rest is truth.csv (then TruthCsv; see below).
#include <cstdint>

#include "core/error.h"
#include "core/recording.h"
#include "core/truth.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  try {
    switch (data[0] % 3) {
      case 0: {
        const auto dir = fuzz::WriteFolder("rec", {{"recording.json", rest}});
        (void)ReadRecordingInfo(dir);
        break;
      }
      case 1: {
        const auto parts = fuzz::SplitParts(rest, 3);
        fuzz::Files files = {{"recording.json", parts[0]}};
        if (parts.size() > 1) files.push_back({"frames.csv", parts[1]});
        if (parts.size() > 2) files.push_back({"truth.csv", parts[2]});
        ReadRecordingOptions options;
        options.check_images = false;
        (void)ReadRecording(fuzz::WriteFolder("rec", files), options);
        break;
      }
      default: {
        std::vector<long> lines;
        const auto rows = ReadTruth(fuzz::WriteScratch("truth.csv", rest), &lines);
        if (lines.size() != rows.size()) fuzz::Finding("ReadTruth: one line per row");
        break;
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
