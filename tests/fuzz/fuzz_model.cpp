// Fuzz target: the model folders (manifest + arrays). The rest of the input after the selector
// byte is split into parts at "%%" lines (tests/fuzz/fuzz_util.h); "@fnv:NAME@" and
// "@bytes:NAME@" in a manifest part become the checksum and size of part file NAME.
//   first byte % 11 = 0: ModelReader::Load + PeekModelType (core/model_folder.h);
//                         parts model.json %% arrays.bin
//                     1: sfa::LinearSfa::Load          (same parts)
//                     2: sfa::SfaNode::Load
//                     3: sfa::HierarchicalNetwork::Load
//                     4: sfa::RidgeRegressor::Load
//                     5: LandmarkSfaEstimator::Load    (localize/landmark_sfa.h)
//                     6: FourierSfaEstimator::Load     (localize/fourier_sfa.h)
//                     7: binary::BinaryPrior::Load     (localize/binary/binary_prior.h)
//                     8: LandmarkDetector::Load (landmarks/detector.h); model.json %% weights.bin
//                     9: ReadManifest (localize/localization_model.h), the map's model folder;
//                        model.json %% landmark_0/arrays.bin %% landmark_0/model.json
//                    10: ViewStreamLandmarks + ReadViewStream(0) (landmarks/views.h);
//                        views.json %% landmark_0.bin
#include <cstdint>

#include "core/checksum.h"
#include "core/error.h"
#include "landmarks/detector.h"
#include "landmarks/views.h"
#include "localize/binary/binary_prior.h"
#include "localize/fourier_sfa.h"
#include "localize/landmark_sfa.h"
#include "localize/localization_model.h"
#include "sfa/hierarchy.h"
#include "sfa/linear_sfa.h"
#include "core/model_folder.h"
#include "sfa/regression.h"
#include "sfa/sfa_node.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// A manifest that parses as a JSON object gets its seal (core/checksum.h), so that the fuzzer
// reaches the fields behind it; the seal itself is tested in tests/core/checksum_test.cpp.
// Text that does not parse is written as it is (the readers' JSON errors).
std::string Sealed(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.contains(slowmark::kManifestSealField)) return text;
  slowmark::SealManifest(&j);
  return j.dump(2);
}

// Part i of `parts` under names[i]; manifests (text parts) get their placeholders filled, the
// last part first, so that a nested manifest's checksum is known to the outer one.
std::filesystem::path Folder(const std::vector<std::string>& parts, const std::vector<std::string>& names) {
  using slowmark::fuzz::Files;
  Files files;
  for (size_t i = 0; i < names.size() && i < parts.size(); ++i) files.push_back({names[i], parts[i]});
  for (size_t i = files.size(); i-- > 0;)
    if (files[i].first.size() > 5 && files[i].first.substr(files[i].first.size() - 5) == ".json")
      files[i].second = Sealed(slowmark::fuzz::FillChecksums(files[i].second, files));
  return slowmark::fuzz::WriteFolder("model", files);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  static const bool same_checksum = fuzz::Fnv1a64Hex("slowmark") == slowmark::Fnv1a64Hex("slowmark");
  if (!same_checksum) fuzz::Finding("fuzz::Fnv1a64Hex differs from core/checksum.h's Fnv1a64Hex");
  if (size == 0) return 0;
  const int selector = data[0] % 11;
  const auto parts = fuzz::SplitParts(fuzz::Rest(data, size), 3);
  const std::vector<std::string> sfa_names = {"model.json", "arrays.bin"};
  try {
    switch (selector) {
      case 0: {
        const auto dir = Folder(parts, sfa_names);
        (void)PeekModelType(dir);
        const auto reader = ModelReader::Load(dir);
        (void)reader.type();
        break;
      }
      case 1: (void)sfa::LinearSfa::Load(Folder(parts, sfa_names)); break;
      case 2: (void)sfa::SfaNode::Load(Folder(parts, sfa_names)); break;
      case 3: (void)sfa::HierarchicalNetwork::Load(Folder(parts, sfa_names)); break;
      case 4: (void)sfa::RidgeRegressor::Load(Folder(parts, sfa_names)); break;
      case 5: (void)LandmarkSfaEstimator::Load(Folder(parts, sfa_names)); break;
      case 6: (void)FourierSfaEstimator::Load(Folder(parts, sfa_names)); break;
      case 7: (void)binary::BinaryPrior::Load(Folder(parts, sfa_names)); break;
      case 8: (void)LandmarkDetector::Load(Folder(parts, {"model.json", "weights.bin"})); break;
      case 9:
        (void)ReadManifest(Folder(parts, {"model.json", "landmark_0/arrays.bin", "landmark_0/model.json"}));
        break;
      default: {
        const auto dir = Folder(parts, {"views.json", "landmark_0.bin"});
        (void)ViewStreamLandmarks(dir);
        (void)ReadViewStream(dir, 0);
        break;
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
