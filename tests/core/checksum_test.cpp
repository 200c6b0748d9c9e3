#include "core/checksum.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace slowmark {
namespace {

std::string SealError(const nlohmann::json& manifest) {
  try {
    CheckManifestSeal(manifest, "m/model.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Checksum, IsTheStandardFnv1a64) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);  // the offset basis 14695981039346656037
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(Fnv1a64Hex(""), "cbf29ce484222325");
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_TRUE(ChecksumMatches("a", "af63dc4c8601ec8c"));
  EXPECT_FALSE(ChecksumMatches("b", "af63dc4c8601ec8c"));
  EXPECT_FALSE(ChecksumMatches("a", "af63dc4c8601ec8d"));
  // The basis written before 2026-12-21 (1469598103934665603) no longer verifies.
  EXPECT_FALSE(ChecksumMatches("a", "44bd8ad473cd9906"));
}

nlohmann::json Manifest() {
  return nlohmann::json::parse(R"({"format": "x", "format_version": 2, "weight": 0.5,
                                   "ids": [1, -2, 3], "files": {"a.bin": "0011223344556677"}})");
}

TEST(Checksum, SealedManifestVerifiesAfterReformatting) {
  nlohmann::json m = Manifest();
  SealManifest(&m);
  ASSERT_TRUE(m.contains(kManifestSealField));
  EXPECT_EQ(SealError(m), "");
  EXPECT_EQ(SealError(nlohmann::json::parse(m.dump(2))), "");  // as written: indented
  EXPECT_EQ(SealError(nlohmann::json::parse(m.dump())), "");
}

TEST(Checksum, EditedManifestIsRefused) {
  nlohmann::json sealed = Manifest();
  SealManifest(&sealed);
  const auto refused = [&](nlohmann::json m) {
    const std::string e = SealError(m);
    EXPECT_NE(e.find("m/model.json: field 'manifest_fnv1a64'"), std::string::npos) << e;
    return !e.empty();
  };
  nlohmann::json m = sealed;
  m["weight"] = 0.4;
  EXPECT_TRUE(refused(m));
  m = sealed;
  m["ids"][1] = 2;
  EXPECT_TRUE(refused(m));
  m = sealed;
  m["weight"] = "0.5";  // a changed type
  EXPECT_TRUE(refused(m));
  m = sealed;
  m["extra"] = 1;  // an added key
  EXPECT_TRUE(refused(m));
  m = sealed;
  m.erase(kManifestSealField);  // a seal lost, e.g. to a flipped bit in its key
  EXPECT_TRUE(refused(m));
  EXPECT_NE(SealError(m).find("missing"), std::string::npos);
  m = sealed;
  m[kManifestSealField] = 7;
  EXPECT_TRUE(refused(m));
}

}  // namespace
}  // namespace slowmark
