// The localization model manifest (model.json of `slowmark map`): round trip, and the checks
// of issue 24 §4 (fusion weights > 0 and finite, integers read exactly).
#include "localize/localization_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class LocalizationModelTest : public testing::TempDirTest {
 protected:
  ModelManifest Manifest(double weight) const {
    ModelManifest m;
    m.method = "landmark-sfa";
    m.camera = CameraModel::Panorama(64, 16, 1.0);
    EstimatorEntry e;
    e.name = "landmark/0";
    e.folder = "landmark_0";
    e.landmark_id = 0;
    e.weight = weight;
    m.estimators.push_back(e);
    return m;
  }
  std::string ErrorOf() const {
    try {
      ReadManifest(root_);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(LocalizationModelTest, RoundTrip) {
  WriteManifest(root_, Manifest(2.5));
  const ModelManifest back = ReadManifest(root_);
  ASSERT_EQ(back.estimators.size(), 1u);
  EXPECT_EQ(back.estimators[0].weight, 2.5);
  EXPECT_EQ(back.estimators[0].landmark_id, 0);
}

// A weight of -1 made every fused row vanish; weights are validated at load.
TEST_F(LocalizationModelTest, WeightsMustBePositiveAndFinite) {
  for (double bad : {-1.0, 0.0, -1e-9}) {
    WriteManifest(root_, Manifest(bad));
    const std::string e = ErrorOf();
    EXPECT_NE(e.find("model.json: field 'estimators[0].weight': must be finite and > 0"), std::string::npos)
        << bad << ": " << e;
  }
  WriteManifest(root_, Manifest(std::numeric_limits<double>::infinity()));  // JSON writes it as null
  EXPECT_NE(ErrorOf().find("field 'weight'"), std::string::npos) << ErrorOf();
}

TEST_F(LocalizationModelTest, IntegersAreReadExactly) {
  WriteManifest(root_, Manifest(1));
  auto j = nlohmann::json::parse(ReadFile(root_ / "model.json"));
  j["estimators"][0]["landmark_id"] = 4294967296LL;
  SealManifest(&j);  // as a faulty writer would have: sealed, with a bad value
  WriteFileAtomic(root_ / "model.json", j.dump());
  EXPECT_NE(ErrorOf().find("field 'landmark_id': must be an integer"), std::string::npos) << ErrorOf();
  j["estimators"][0]["landmark_id"] = 0.5;
  SealManifest(&j);
  WriteFileAtomic(root_ / "model.json", j.dump());
  EXPECT_NE(ErrorOf().find("field 'landmark_id': must be an integer"), std::string::npos) << ErrorOf();
}

// Found while writing the fuzz target: a "files" key is joined to the folder, so an absolute
// path or one through '..' read any file (/dev/zero: forever). Keys must stay in the folder.
TEST_F(LocalizationModelTest, ChecksummedFilesStayInsideTheFolder) {
  for (const std::string key : {"/dev/zero", "../model.json", "landmark_0/../../x"}) {
    WriteManifest(root_, Manifest(1));
    auto j = nlohmann::json::parse(ReadFile(root_ / "model.json"));
    j["files"][key] = "0000000000000000";
    SealManifest(&j);
    WriteFileAtomic(root_ / "model.json", j.dump());
    EXPECT_NE(ErrorOf().find("'" + key + "' is not a path inside the model folder"), std::string::npos)
        << key << ": " << ErrorOf();
  }
}

}  // namespace
}  // namespace slowmark
