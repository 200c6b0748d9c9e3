// Fuzz target: COLMAP's text model files (poses/colmap_model.h).
//   first byte % 4 = 0: ReadCamerasText, the rest is cameras.txt;
//                    1: ReadImagesText, images.txt;
//                    2: ReadPoints3DText, points3D.txt;
//                    3: ReadColmapModel on a text model, parts
//                       cameras.txt %% images.txt %% points3D.txt; then ReprojectionStats of
//                       every image, and the model written (WriteColmapModelText) and read back:
//                       the writer promises numbers that read back bit-exactly.
#include <cstdint>

#include "core/error.h"
#include "poses/colmap_model.h"
#include "poses/colmap_projection.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  ColmapModel model;
  try {
    switch (data[0] % 4) {
      case 0: (void)ReadCamerasText(fuzz::WriteScratch("cameras.txt", rest)); return 0;
      case 1: (void)ReadImagesText(fuzz::WriteScratch("images.txt", rest)); return 0;
      case 2: (void)ReadPoints3DText(fuzz::WriteScratch("points3D.txt", rest)); return 0;
      default: {
        const auto parts = fuzz::SplitParts(rest, 3);
        const char* names[] = {"cameras.txt", "images.txt", "points3D.txt"};
        fuzz::Files files;
        for (size_t i = 0; i < parts.size(); ++i) files.push_back({names[i], parts[i]});
        model = ReadColmapModel(fuzz::WriteFolder("colmap", files));
        break;
      }
    }
  } catch (const Error&) {
    return 0;
  }
  for (const auto& [id, image] : model.images) {
    try {
      (void)ReprojectionStats(model, id);
    } catch (const Error&) {
    }
  }
  try {
    WriteColmapModelText(model, fuzz::ScratchDir() / "colmap_again");
  } catch (const Error&) {
    return 0;  // a model the text form cannot hold (documented)
  }
  try {
    const ColmapModel again = ReadColmapModel(fuzz::ScratchDir() / "colmap_again");
    if (again.cameras.size() != model.cameras.size() || again.images.size() != model.images.size() ||
        again.points.size() != model.points.size())
      fuzz::Finding("COLMAP text round trip: counts differ");
  } catch (const Error& e) {
    fuzz::Finding(std::string("COLMAP text round trip refused: ") + e.what());
  }
  return 0;
}
