#include "core/model_folder.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/error.h"
#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

class CorruptModel : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    model_ = root_ / "m";
    ModelWriter writer("linear_sfa");
    writer.meta()["input_dim"] = 3;
    writer.Put("mean", Eigen::MatrixXd::Zero(1, 3));
    writer.Put("weights", Eigen::MatrixXd::Identity(3, 2));
    writer.Save(model_);
  }
  std::string ErrorOf() {
    try {
      ModelReader::Load(model_);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path model_;
};

TEST_F(CorruptModel, TruncatedArraysAreRejected) {
  const std::string bytes = ReadFile(model_ / "arrays.bin");
  WriteFileAtomic(model_ / "arrays.bin", bytes.substr(0, bytes.size() - 8));
  EXPECT_NE(ErrorOf().find("differs from the manifest"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, ChecksumMismatchIsRejected) {
  std::string bytes = ReadFile(model_ / "arrays.bin");
  bytes[bytes.size() - 3] ^= 0x55;
  WriteFileAtomic(model_ / "arrays.bin", bytes);
  EXPECT_NE(ErrorOf().find("checksum"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, OtherVersionIsRejected) {
  auto manifest = nlohmann::json::parse(ReadFile(model_ / "model.json"));
  manifest["format_version"] = 99;
  WriteFileAtomic(model_ / "model.json", manifest.dump());
  EXPECT_NE(ErrorOf().find("version 99"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, EditedManifestIsRejected) {
  auto manifest = nlohmann::json::parse(ReadFile(model_ / "model.json"));
  manifest["meta"]["edited"] = true;
  WriteFileAtomic(model_ / "model.json", manifest.dump(2));
  EXPECT_NE(ErrorOf().find("manifest_fnv1a64"), std::string::npos) << ErrorOf();
}

TEST_F(CorruptModel, TypeIsReadWithoutTheArrays) {
  WriteFileAtomic(model_ / "arrays.bin", "damaged");
  EXPECT_EQ(PeekModelType(model_), "linear_sfa");
  EXPECT_THROW(ModelReader::Load(model_).RequireType("sfa_node"), Error);
}

TEST_F(CorruptModel, IntegersAreReadExactly) {
  ModelWriter writer("x");
  writer.meta()["n"] = 0.5;
  writer.meta()["big"] = 4294967296LL;
  writer.meta()["seed"] = -1;
  writer.Put("a", Eigen::MatrixXd::Ones(1, 1));
  writer.Save(root_ / "ints");
  const ModelReader reader = ModelReader::Load(root_ / "ints");
  const auto error_of = [&](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of([&] { reader.Meta<int>(reader.meta(), "n"); }).find("field 'n': must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { reader.Meta<int>(reader.meta(), "big"); }).find("field 'big': must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { reader.Meta<std::uint64_t>(reader.meta(), "seed"); }).find("field 'seed'"),
            std::string::npos);
  EXPECT_EQ(reader.Meta<long>(reader.meta(), "big"), 4294967296L);
}

// The manifest rules of any folder (the detector's and the view streams' manifests).
class ManifestFolder : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    AtomicDirectory folder(root_ / "f", false);
    WriteFileAtomic(folder.path() / "data.bin", "payload");
    WriteSealedManifest(folder, "thing.json",
                        {{"format", "slowmark-thing"}, {"format_version", 3}, {"files", {{"data.bin", FileEntry("payload")}}}});
    folder.Commit();
  }
  const ManifestFormat format_{"thing.json", "slowmark-thing", 3, "a thing folder", "make it again"};
  std::string ErrorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
  void Rewrite(const std::function<void(nlohmann::json&)>& edit, bool seal = true) {
    nlohmann::json j = nlohmann::json::parse(ReadFile(root_ / "f" / "thing.json"));
    edit(j);
    if (seal) SealManifest(&j);
    WriteFileAtomic(root_ / "f" / "thing.json", j.dump(2));
  }
};

TEST_F(ManifestFolder, RoundTrip) {
  const nlohmann::json j = ReadModelManifest(root_ / "f", format_);
  EXPECT_EQ(ReadListedFile(root_ / "f", "data.bin", j["files"]["data.bin"], "thing.json"), "payload");
  EXPECT_EQ(FileEntry("payload")["bytes"], 7);
}

TEST_F(ManifestFolder, RefusesWhatIsNotThisFormat) {
  EXPECT_NE(ErrorOf([&] { ReadModelManifest(root_ / "none", format_); }).find("none: not a thing folder"),
            std::string::npos);
  Rewrite([](nlohmann::json& j) { j["format"] = "other"; });
  EXPECT_NE(ErrorOf([&] { ReadModelManifest(root_ / "f", format_); }).find("thing.json: field 'format': not a thing folder"),
            std::string::npos);
  Rewrite([](nlohmann::json& j) { j["format"] = "slowmark-thing"; j["format_version"] = 2; });
  const std::string version = ErrorOf([&] { ReadModelManifest(root_ / "f", format_); });
  EXPECT_NE(version.find("field 'format_version': version 2 is not supported"), std::string::npos) << version;
  EXPECT_NE(version.find("make it again"), std::string::npos) << version;
  Rewrite([](nlohmann::json& j) { j["format_version"] = 3; j["extra"] = 1; }, false);
  EXPECT_NE(ErrorOf([&] { ReadModelManifest(root_ / "f", format_); }).find("field 'manifest_fnv1a64'"), std::string::npos);
  WriteFileAtomic(root_ / "f" / "thing.json", "{\"format\": ");
  EXPECT_NE(ErrorOf([&] { ReadModelManifest(root_ / "f", format_); }).find("thing.json: malformed JSON"), std::string::npos);
}

TEST_F(ManifestFolder, ListedFilesAreChecked) {
  const nlohmann::json entry = FileEntry("payload");
  EXPECT_NE(ErrorOf([&] { ReadListedFile(root_ / "f", "/dev/zero", entry, "thing.json"); })
                .find("thing.json: field 'file': '/dev/zero' is not a file name in the folder"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadListedFile(root_ / "f", "..", entry, "thing.json"); }).find("field 'file'"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadListedFile(root_ / "f", "data.bin", {{"bytes", 7}}, "thing.json"); })
                .find("thing.json: field 'fnv1a64': missing"),
            std::string::npos);
  WriteFileAtomic(root_ / "f" / "data.bin", "payloa");
  EXPECT_NE(ErrorOf([&] { ReadListedFile(root_ / "f", "data.bin", entry, "thing.json"); })
                .find("data.bin: size 6 bytes differs from the manifest's 7"),
            std::string::npos);
  WriteFileAtomic(root_ / "f" / "data.bin", "PAYLOAD");
  EXPECT_NE(ErrorOf([&] { ReadListedFile(root_ / "f", "data.bin", entry, "thing.json"); }).find("data.bin: checksum mismatch"),
            std::string::npos);
}

}  // namespace
}  // namespace slowmark
