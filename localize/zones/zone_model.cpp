#include "localize/zones/zone_model.h"

#include <algorithm>
#include <cstdint>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_read.h"
#include "core/model_folder.h"
#include "core/options.h"
#include "core/typed_arrays.h"

namespace fs = std::filesystem;

namespace slowmark::zones {
namespace {

constexpr const char* kWordsFile = "words.bin";
constexpr int kZoneBytes = kMaxZones / 8;

constexpr std::array<Space, kSpaceCount> kSpaces = {Space::kSift, Space::kHue, Space::kGrey};

nlohmann::json OptionsJson(const ZoneModelOptions& o) {
  const ZoneFeatureOptions& f = o.features;
  const ZoneDictionaryOptions& d = o.dictionary;
  return {{"features",
           {{"window_px_at_240", f.window_px_at_240},
            {"min_window_px", f.min_window_px},
            {"sift_max_features", f.sift_max_features},
            {"sift_contrast_threshold", f.sift_contrast_threshold},
            {"sift_image_scale", f.sift_image_scale},
            {"hue_min_saturation", f.hue_min_saturation},
            {"hue_min_value", f.hue_min_value},
            {"hue_min_coloured", f.hue_min_coloured}}},
          {"dictionary",
           {{"sift_threshold", d.sift_threshold}, {"hue_threshold", d.hue_threshold}, {"grey_threshold", d.grey_threshold}}},
          {"search", {{"forest_trees", o.search.forest_trees}, {"checks", o.search.checks}}}};
}

ZoneModelOptions OptionsFromJson(const nlohmann::json& j, const std::string& where) {
  ZoneModelOptions o;
  const nlohmann::json f = JsonField<nlohmann::json>(j, "features", where);
  const std::string fw = where + " features";
  o.features.window_px_at_240 = JsonField<int>(f, "window_px_at_240", fw);
  o.features.min_window_px = JsonField<int>(f, "min_window_px", fw);
  o.features.sift_max_features = JsonField<int>(f, "sift_max_features", fw);
  o.features.sift_contrast_threshold = JsonField<double>(f, "sift_contrast_threshold", fw);
  o.features.sift_image_scale = JsonField<double>(f, "sift_image_scale", fw);
  // The hue gate came later: a model without it used every pixel and every window (0, 0, 0).
  o.features.hue_min_saturation = f.contains("hue_min_saturation") ? JsonField<int>(f, "hue_min_saturation", fw) : 0;
  o.features.hue_min_value = f.contains("hue_min_value") ? JsonField<int>(f, "hue_min_value", fw) : 0;
  o.features.hue_min_coloured = f.contains("hue_min_coloured") ? JsonField<double>(f, "hue_min_coloured", fw) : 0;
  const nlohmann::json d = JsonField<nlohmann::json>(j, "dictionary", where);
  const std::string dw = where + " dictionary";
  o.dictionary.sift_threshold = JsonField<double>(d, "sift_threshold", dw);
  o.dictionary.hue_threshold = JsonField<double>(d, "hue_threshold", dw);
  o.dictionary.grey_threshold = JsonField<double>(d, "grey_threshold", dw);
  o.search = WordSearchOptions{};  // absent: a model learned before the search was stored, with the exact one
  if (j.contains("search")) {
    const nlohmann::json s = JsonField<nlohmann::json>(j, "search", where);
    o.search.forest_trees = JsonField<int>(s, "forest_trees", where + " search");
    o.search.checks = JsonField<int>(s, "checks", where + " search");
  }
  try {
    o.Check();
  } catch (const UsageError& e) {
    throw Error(where + ": " + e.what());
  }
  return o;
}

// The zone bit sets as bytes, kZoneBytes per word (bit z of byte z / 8), and back.
std::string ZoneBytes(const std::vector<std::uint64_t>& sets) {
  std::string bytes(sets.size() / kZoneBlocks * kZoneBytes, '\0');
  for (size_t w = 0; w < sets.size() / kZoneBlocks; ++w)
    for (int z = 0; z < kMaxZones; ++z)
      if ((sets[w * kZoneBlocks + size_t(z / 64)] >> (z % 64)) & 1u) bytes[w * kZoneBytes + size_t(z / 8)] |= char(1 << (z % 8));
  return bytes;
}

std::vector<std::uint64_t> ZoneSets(const std::string& bytes, int zones, const std::string& where) {
  const size_t words = bytes.size() / kZoneBytes;
  std::vector<std::uint64_t> sets(words * kZoneBlocks, 0);
  for (size_t w = 0; w < words; ++w) {
    bool any = false;
    for (int z = 0; z < kMaxZones; ++z) {
      if (!((std::uint8_t(bytes[w * kZoneBytes + size_t(z / 8)]) >> (z % 8)) & 1u)) continue;
      if (z >= zones)
        throw Error(where + ": word " + std::to_string(w) + " is marked seen in zone " + std::to_string(z) +
                    ", but the model has " + std::to_string(zones) + " zones");
      sets[w * kZoneBlocks + size_t(z / 64)] |= std::uint64_t(1) << (z % 64);
      any = true;
    }
    if (!any) throw Error(where + ": word " + std::to_string(w) + " was seen in no zone");
  }
  return sets;
}

}  // namespace

double ZoneDictionaryOptions::Threshold(Space space) const {
  switch (space) {
    case Space::kSift: return sift_threshold;
    case Space::kHue: return hue_threshold;
    case Space::kGrey: return grey_threshold;
  }
  return 0;
}

void ZoneDictionaryOptions::Check() const {
  const char* o = "ZoneDictionaryOptions";
  CheckOption(sift_threshold > 0 && sift_threshold <= 2, o, "sift_threshold", "must be in (0, 2]", sift_threshold);
  CheckOption(hue_threshold > 0 && hue_threshold <= 2, o, "hue_threshold", "must be in (0, 2]", hue_threshold);
  CheckOption(grey_threshold > 0 && grey_threshold <= 2, o, "grey_threshold", "must be in (0, 2]", grey_threshold);
}

void ZoneModelOptions::Check() const {
  features.Check();
  dictionary.Check();
  search.Check();
}

ZoneModel::ZoneModel(const ZoneModelOptions& options) : options_(options) {
  options_.Check();
  for (const Space s : kSpaces) dictionaries_.emplace_back(SpaceDims(s), SpaceMetric(s), options_.dictionary.Threshold(s), options_.search);
}

int ZoneModel::ZoneId(const std::string& name) const {
  const auto it = std::find(zones_.begin(), zones_.end(), name);
  return it == zones_.end() ? -1 : int(it - zones_.begin());
}

int ZoneModel::AddZone(const std::string& name) {
  const int id = ZoneId(name);
  if (id >= 0) return id;
  if (name.empty()) throw Error("zone model: a zone needs a name");
  if (int(zones_.size()) >= kMaxZones)
    throw Error("zone model: zone '" + name + "' would be zone " + std::to_string(kMaxZones + 1) + "; a model holds at most " +
                std::to_string(kMaxZones) + " zones");
  zones_.push_back(name);
  return int(zones_.size()) - 1;
}

long ZoneModel::WordCount() const {
  long n = 0;
  for (const Dictionary& d : dictionaries_) n += d.size();
  return n;
}

ZoneModel ZoneModel::WithSearch(const WordSearchOptions& search) const {
  ZoneModelOptions options = options_;
  options.search = search;
  ZoneModel copy(options);
  copy.zones_ = zones_;
  copy.learning_ = learning_;
  for (const Space s : kSpaces)
    copy.dictionaries_[size_t(s)].Restore(dictionaries_[size_t(s)].index().words(), dictionaries_[size_t(s)].zone_sets());
  return copy;
}

void ZoneModel::FindWords(const ImageFeatures& features, ImageWords* out) const {
  for (const Space s : kSpaces) {
    const int n = features.Count(s);
    std::vector<int>& words = out->words[size_t(s)];
    words.resize(size_t(n));
    for (int i = 0; i < n; ++i) words[size_t(i)] = dictionaries_[size_t(s)].Find(features.Feature(s, i));
  }
}

LearnCounts ZoneModel::Learn(const std::vector<const ImageFeatures*>& images, int zone) {
  SLOWMARK_CHECK(zone >= 0 && zone < int(zones_.size())) << "Learn: zone " << zone << " out of range";
  LearnCounts counts;
  for (const ImageFeatures* image : images)
    for (const Space s : kSpaces) {
      Dictionary& d = dictionaries_[size_t(s)];
      for (int i = 0; i < image->Count(s); ++i) {
        bool added = false;
        d.MarkSeen(d.FindOrAdd(image->Feature(s, i), &added), zone);
        ++counts.features;
        counts.new_words += added ? 1 : 0;
      }
    }
  return counts;
}

std::array<const Dictionary*, kSpaceCount> ZoneModel::Dictionaries() const {
  return {&dictionaries_[0], &dictionaries_[1], &dictionaries_[2]};
}

ZoneDecision ZoneModel::Localize(const std::vector<const ImageWords*>& images, const VotingOptions& voting,
                                 VoteScratch* scratch) const {
  return DecideZone(Dictionaries(), int(zones_.size()), images, voting, scratch);
}

void ZoneModel::Save(const fs::path& dir, bool overwrite) const {
  TypedArrayWriter arrays;
  nlohmann::json spaces = nlohmann::json::array();
  for (const Space s : kSpaces) {
    const Dictionary& d = dictionaries_[size_t(s)];
    const std::string name = SpaceName(s);
    arrays.PutF32(name + "_words", d.index().words(), {std::uint64_t(d.size()), std::uint64_t(d.dims())});
    arrays.PutU8(name + "_zones", ZoneBytes(d.zone_sets()), {std::uint64_t(d.size()), std::uint64_t(kZoneBytes)});
    spaces.push_back({{"name", name}, {"dims", d.dims()}, {"metric", MetricName(d.metric())},
                      {"threshold", d.threshold()}, {"words", d.size()}});
  }
  const std::string bytes = arrays.Serialize();
  const nlohmann::json manifest = {{"format", kZoneModelFormat},
                                   {"format_version", kZoneModelFormatVersion},
                                   {"options", OptionsJson(options_)},
                                   {"zones", zones_},
                                   {"spaces", spaces},
                                   {"learning", learning_},
                                   {"files", {{kWordsFile, FileEntry(bytes)}}}};
  AtomicDirectory folder(dir, overwrite);
  WriteFileAtomic(folder.path() / kWordsFile, bytes);
  WriteSealedManifest(folder, "model.json", manifest);
  folder.Commit();
}

ZoneModel ZoneModel::Load(const fs::path& dir) {
  const std::string manifest_file = (dir / "model.json").string();
  const nlohmann::json j = ReadModelManifest(
      dir, {"model.json", kZoneModelFormat, kZoneModelFormatVersion, "a zone model",
            "a model from another slowmark version: learn it again"});
  ZoneModel model(OptionsFromJson(JsonField<nlohmann::json>(j, "options", manifest_file), manifest_file + " options"));
  for (const std::string& name : JsonField<std::vector<std::string>>(j, "zones", manifest_file)) {
    if (name.empty() || model.ZoneId(name) >= 0)
      throw Error(manifest_file + ": field 'zones': empty or repeated zone name '" + name + "'");
    model.AddZone(name);
  }
  model.learning_ = JsonField<nlohmann::json>(j, "learning", manifest_file);
  const nlohmann::json files = JsonField<nlohmann::json>(j, "files", manifest_file);
  const std::string words_file = (dir / kWordsFile).string();
  const auto arrays = ParseTypedArrays(
      ReadListedFile(dir, kWordsFile, JsonField<nlohmann::json>(files, kWordsFile, manifest_file + " files"), manifest_file),
      words_file);
  const nlohmann::json spaces = JsonField<nlohmann::json>(j, "spaces", manifest_file);
  if (!spaces.is_array() || spaces.size() != kSpaces.size())
    throw Error(manifest_file + ": field 'spaces': must list the 3 spaces sift, hue, grey");
  for (const Space s : kSpaces) {
    const nlohmann::json& entry = spaces[size_t(s)];
    const std::string where = manifest_file + " spaces[" + std::to_string(int(s)) + "]";
    if (JsonField<std::string>(entry, "name", where) != SpaceName(s))
      throw Error(where + ": field 'name': expected \"" + std::string(SpaceName(s)) + "\"");
    const long words = JsonField<long>(entry, "words", where);
    if (words < 0 || words > 100000000L) throw Error(where + ": field 'words': must be in 0..100000000");
    const std::string name = SpaceName(s);
    const TypedArray& w = RequireArray(arrays, name + "_words", "f32", {words, SpaceDims(s)}, words_file);
    const TypedArray& z = RequireArray(arrays, name + "_zones", "u8", {words, kZoneBytes}, words_file);
    model.dictionaries_[size_t(s)].Restore(w.F32(), ZoneSets(z.bytes, int(model.zones_.size()),
                                                             words_file + ": array '" + name + "_zones'"));
  }
  return model;
}

}  // namespace slowmark::zones
