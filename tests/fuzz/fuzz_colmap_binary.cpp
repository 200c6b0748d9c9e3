// Fuzz target: COLMAP's binary model files (poses/colmap_model.h).
//   first byte % 4 = 0: ReadCamerasBinary, the rest is cameras.bin;
//                    1: ReadImagesBinary, images.bin;
//                    2: ReadPoints3DBinary, points3D.bin;
//                    3: ReadColmapModel on a binary model, parts
//                       cameras.bin %% images.bin %% points3D.bin (the separator is the text
//                       line "%%"; binary parts that hold "\n%%\n" cannot be expressed, which
//                       the single-file selectors cover), then ReprojectionStats of every image.
#include <cstdint>

#include "core/error.h"
#include "poses/colmap_model.h"
#include "poses/colmap_projection.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  try {
    switch (data[0] % 4) {
      case 0: (void)ReadCamerasBinary(fuzz::WriteScratch("cameras.bin", rest)); break;
      case 1: (void)ReadImagesBinary(fuzz::WriteScratch("images.bin", rest)); break;
      case 2: (void)ReadPoints3DBinary(fuzz::WriteScratch("points3D.bin", rest)); break;
      default: {
        const auto parts = fuzz::SplitParts(rest, 3);
        const char* names[] = {"cameras.bin", "images.bin", "points3D.bin"};
        fuzz::Files files;
        for (size_t i = 0; i < parts.size(); ++i) files.push_back({names[i], parts[i]});
        const ColmapModel model = ReadColmapModel(fuzz::WriteFolder("colmap", files));
        for (const auto& [id, image] : model.images) {
          try {
            (void)ReprojectionStats(model, id);
          } catch (const Error&) {
          }
        }
        break;
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
