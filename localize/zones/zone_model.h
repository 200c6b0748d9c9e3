// The zone model (ICRA 2007 §III-B, §IV): the zones' names as the user gave them, and one
// incremental dictionary per feature space (localize/zones/dictionary.h) whose words know the
// zones they were seen in. Localization is the two-stage vote of localize/zones/voting.h;
// learning labels every feature of the given images with one zone (new features become words).
//
// Model folder (docs/zones.md, docs/formats.md), written atomically (core/atomic_file.h) with a
// sealed manifest (core/model_folder.h):
//   model.json  format "slowmark-zones-model", format_version 1, the options it was built with
//               (features and thresholds: they fix what its words mean), "zones" (names, in id
//               order), "spaces" (name, dims, metric, threshold, words per space), "learning"
//               (what the runs that built it asked and learned), files.words.bin
//   words.bin   typed arrays (core/typed_arrays.h): per space <space>_words f32 [words, dims]
//               and <space>_zones u8 [words, 32], the bit set of the zones each word was seen in
//               (bit z of byte z / 8)
// Load checks every count and zone bit against the manifest and refuses, naming the file and
// the field.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "localize/zones/dictionary.h"
#include "localize/zones/voting.h"
#include "localize/zones/zone_features.h"

namespace slowmark::zones {

inline constexpr int kZoneModelFormatVersion = 1;
inline constexpr const char* kZoneModelFormat = "slowmark-zones-model";

struct ZoneDictionaryOptions {
  // Defaults chosen on big's learning run (seed 11, docs/results/zones.md): 0.6 / 0.15 / 0.15
  // gave 64 % correct and 6 % wrong on that run itself, these 95 % and 5 %.
  double sift_threshold = 0.45;  // a SIFT feature farther than this from every word is a new word; L2 of unit descriptors, (0, 2]
  double hue_threshold = 0.05;   // the same for hue histograms, χ² (histograms sum to 1), (0, 2]
  double grey_threshold = 0.08;  // the same for grey-level histograms, χ², (0, 2]
  double Threshold(Space space) const;
  void Check() const;
};

struct ZoneModelOptions {
  ZoneFeatureOptions features;
  ZoneDictionaryOptions dictionary;
  // The nearest-word search of all three spaces (word_index.h). Stored in model.json
  // ("search"); a model written before it was stored was learned with the exact search and
  // loads with forest_trees 0.
  WordSearchOptions search = {4, 32};
  void Check() const;
};

struct LearnCounts {
  long features = 0;    // features labelled
  long new_words = 0;   // of which became new words
};

class ZoneModel {
 public:
  explicit ZoneModel(const ZoneModelOptions& options = {});

  const ZoneModelOptions& options() const { return options_; }
  const std::vector<std::string>& zones() const { return zones_; }
  // The zone's id, or -1.
  int ZoneId(const std::string& name) const;
  // The zone's id, adding it when new; throws Error beyond kMaxZones zones or for an empty name.
  int AddZone(const std::string& name);
  const Dictionary& dictionary(Space space) const { return dictionaries_[size_t(space)]; }
  long WordCount() const;
  // The three dictionaries, indexed by Space (for TwoStageVote).
  std::array<const Dictionary*, kSpaceCount> Dictionaries() const;

  // The same model (zones, words, zone sets, learning record) with another nearest-word search:
  // its index is built anew (for comparing searches on one model; answers may differ when one
  // of them is approximate).
  ZoneModel WithSearch(const WordSearchOptions& search) const;

  // The words of an image's features (nothing is added).
  void FindWords(const ImageFeatures& features, ImageWords* out) const;
  // Labels every feature of `images` with `zone` (an id of zones()), adding new words.
  LearnCounts Learn(const std::vector<const ImageFeatures*>& images, int zone);
  // Two-stage voting over the images' words (voting.h).
  ZoneDecision Localize(const std::vector<const ImageWords*>& images, const VotingOptions& voting,
                        VoteScratch* scratch) const;

  // What the learning runs did (answers asked, images learned); kept in model.json and added
  // to by every run that continues the model.
  nlohmann::json& learning() { return learning_; }
  const nlohmann::json& learning() const { return learning_; }

  // Writes the model folder atomically (replacing an existing one when overwrite is true).
  void Save(const std::filesystem::path& dir, bool overwrite = false) const;
  // Throws Error naming the file and the field when the folder is not a valid zone model.
  static ZoneModel Load(const std::filesystem::path& dir);

 private:
  ZoneModelOptions options_;
  std::vector<std::string> zones_;
  std::vector<Dictionary> dictionaries_;  // indexed by Space
  nlohmann::json learning_ = nlohmann::json::object();
};

}  // namespace slowmark::zones
