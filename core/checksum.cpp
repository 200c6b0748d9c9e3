#include "core/checksum.h"

#include <cstdio>

#include "core/error.h"

namespace slowmark {
namespace {
// The compact, key-sorted serialization the seal covers: the manifest without its seal.
std::string SealedText(const nlohmann::json& manifest) {
  nlohmann::json copy = manifest;
  copy.erase(kManifestSealField);
  return copy.dump();
}
}  // namespace

std::uint64_t Fnv1a64(const std::string& bytes) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string Fnv1a64Hex(const std::string& bytes) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
  return hex;
}

bool ChecksumMatches(const std::string& bytes, const std::string& hex) { return hex == Fnv1a64Hex(bytes); }

void SealManifest(nlohmann::json* manifest) {
  SLOWMARK_CHECK(manifest->is_object()) << "a manifest must be a JSON object";
  (*manifest)[kManifestSealField] = Fnv1a64Hex(SealedText(*manifest));
}

void CheckManifestSeal(const nlohmann::json& manifest, const std::string& file) {
  const std::string where = file + ": field '" + kManifestSealField + "'";
  if (!manifest.is_object() || !manifest.contains(kManifestSealField))
    throw Error(where + ": missing (the manifest was damaged, or written by another slowmark version)");
  const nlohmann::json& seal = manifest.at(kManifestSealField);
  if (!seal.is_string() || !ChecksumMatches(SealedText(manifest), seal.get<std::string>()))
    throw Error(where + ": the manifest fails its checksum (it was edited or is damaged)");
}

}  // namespace slowmark
