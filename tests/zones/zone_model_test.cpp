#include "localize/zones/zone_model.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/core/test_dir.h"
#include "tests/zones/zone_test_util.h"

namespace slowmark::zones {
namespace {

class ZoneModelTest : public testing::TempDirTest {
 protected:
  // A model taught zone z from two images of zone z, for z = 0, 1, 2.
  ZoneModel Taught() {
    ZoneModel model;
    ZoneFeatureExtractor extractor(model.options().features);
    const char* names[] = {"front lawn", "orchard", "patio"};
    for (int z = 0; z < 3; ++z) {
      ImageFeatures a, b;
      extractor.Extract(testing::ZoneImage(z, 1), &a);
      extractor.Extract(testing::ZoneImage(z, 2), &b);
      model.Learn({&a, &b}, model.AddZone(names[z]));
    }
    return model;
  }
  ZoneDecision LocalizeImage(const ZoneModel& model, int zone, unsigned seed) {
    ZoneFeatureExtractor extractor(model.options().features);
    ImageFeatures f;
    extractor.Extract(testing::ZoneImage(zone, seed), &f);
    ImageWords w;
    model.FindWords(f, &w);
    VoteScratch scratch;
    return model.Localize({&w}, VotingOptions{}, &scratch);
  }
};

TEST_F(ZoneModelTest, DefaultsPassCheck) { EXPECT_NO_THROW(ZoneModelOptions{}.Check()); }

TEST_F(ZoneModelTest, RecognizesTaughtZones) {
  const ZoneModel model = Taught();
  for (int z = 0; z < 3; ++z) EXPECT_EQ(LocalizeImage(model, z, 9).zone, z) << z;
}

TEST_F(ZoneModelTest, SaveLoadRoundTrip) {
  const ZoneModel model = Taught();
  model.Save(root_ / "m");
  const ZoneModel back = ZoneModel::Load(root_ / "m");
  EXPECT_EQ(back.zones(), model.zones());
  for (const Space s : {Space::kSift, Space::kHue, Space::kGrey}) {
    EXPECT_EQ(back.dictionary(s).index().words(), model.dictionary(s).index().words());
    EXPECT_EQ(back.dictionary(s).zone_sets(), model.dictionary(s).zone_sets());
  }
  {
    ZoneFeatureExtractor extractor(model.options().features);
    ImageFeatures f;
    extractor.Extract(testing::ZoneImage(1, 5), &f);
    ImageWords wa, wb;
    model.FindWords(f, &wa);
    back.FindWords(f, &wb);
    for (int s = 0; s < 3; ++s) EXPECT_EQ(wa.words[size_t(s)], wb.words[size_t(s)]) << "space " << s;
  }
  for (int z = 0; z < 3; ++z) {
    const ZoneDecision a = LocalizeImage(model, z, 5), b = LocalizeImage(back, z, 5);
    EXPECT_EQ(a.zone, b.zone);
    EXPECT_EQ(a.quality, b.quality);
  }
  EXPECT_THROW(model.Save(root_ / "m"), Error);  // exists, no overwrite
}

TEST_F(ZoneModelTest, LoadRefusesBrokenFolders) {
  EXPECT_THROW(ZoneModel::Load(root_ / "none"), Error);
  Taught().Save(root_ / "m");
  // A flipped byte in words.bin: checksum.
  std::string bytes = ReadFile(root_ / "m" / "words.bin");
  bytes[bytes.size() / 2] ^= 1;
  testing::WriteText(root_ / "m" / "words.bin", bytes);
  try {
    ZoneModel::Load(root_ / "m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("words.bin: checksum mismatch"), std::string::npos) << e.what();
  }
}

TEST_F(ZoneModelTest, ZonesHaveNamesAndALimit) {
  ZoneModel model;
  EXPECT_THROW(model.AddZone(""), Error);
  for (int z = 0; z < kMaxZones; ++z) model.AddZone("z" + std::to_string(z));
  EXPECT_EQ(model.AddZone("z7"), 7);
  EXPECT_THROW(model.AddZone("one too many"), Error);
}

}  // namespace
}  // namespace slowmark::zones
