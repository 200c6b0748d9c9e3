#pragma once
// Checksums of the model folders (docs/formats.md "Checksums").
//
// Every model folder (SFA models, detectors, view streams, localization models) names each of
// its files in its manifest with the file's FNV-1a 64-bit hash, and seals the manifest itself:
// the field `manifest_fnv1a64` holds the hash of the manifest without that field, serialized
// compactly with sorted keys (nlohmann::json::dump()). A reader re-serializes what it parsed the
// same way, so the seal survives reformatting but not a changed value, key or type.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace slowmark {

// FNV-1a 64-bit hash of a byte string, with the standard offset basis 14695981039346656037 and
// prime 1099511628211.
std::uint64_t Fnv1a64(const std::string& bytes);
// Fnv1a64 as 16 lowercase hex digits, as the manifests store it.
std::string Fnv1a64Hex(const std::string& bytes);
// Does `hex` (as the manifests store it) match the hash of `bytes`?
bool ChecksumMatches(const std::string& bytes, const std::string& hex);

// The manifest field that holds the manifest's own checksum.
inline constexpr const char* kManifestSealField = "manifest_fnv1a64";
// Sets manifest[kManifestSealField] to the hash of the manifest without it. `manifest` must be
// a JSON object.
void SealManifest(nlohmann::json* manifest);
// Throws slowmark::Error naming `file` and the field when the seal is missing or does not match
// (the manifest was edited or is damaged).
void CheckManifestSeal(const nlohmann::json& manifest, const std::string& file);

}  // namespace slowmark
