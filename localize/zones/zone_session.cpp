#include "localize/zones/zone_session.h"

#include <algorithm>
#include <iomanip>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"

namespace slowmark::zones {
namespace {

// Features (and, for a model that does not change, words) of a recording's frames, computed once
// and dropped when no later localization needs them.
class FrameCache {
 public:
  FrameCache(const Recording& recording, const ZoneModel& model)
      : recording_(recording), model_(model), extractor_(model.options().features) {}

  const ImageFeatures& Features(size_t index) {
    auto it = features_.find(index);
    if (it != features_.end()) return it->second;
    ImageFeatures& f = features_[index];
    extractor_.Extract(recording_.LoadImage(index), &f, recording_.ImagePath(index).string());
    return f;
  }
  // The frame's words; cached when `keep` (the model is not learning).
  const ImageWords& Words(size_t index, bool keep) {
    if (keep) {
      auto it = words_.find(index);
      if (it != words_.end()) return it->second;
    }
    ImageWords& w = keep ? words_[index] : scratch_words_;
    model_.FindWords(Features(index), &w);
    return w;
  }
  void DropBefore(size_t index) {
    features_.erase(features_.begin(), features_.lower_bound(index));
    words_.erase(words_.begin(), words_.lower_bound(index));
  }

 private:
  const Recording& recording_;
  const ZoneModel& model_;
  ZoneFeatureExtractor extractor_;
  std::map<size_t, ImageFeatures> features_;
  std::map<size_t, ImageWords> words_;
  ImageWords scratch_words_;
};

// The frames a localization starting at `start` may use (the next-frames rule).
std::vector<size_t> WindowFrames(size_t start, size_t frames, const VotingOptions& voting) {
  std::vector<size_t> window;
  for (size_t i = start; i < frames && int(window.size()) < voting.max_images; i += size_t(voting.frame_step))
    window.push_back(i);
  return window;
}

ZoneDecision Localize(const ZoneModel& model, FrameCache* cache, const std::vector<size_t>& window,
                      const VotingOptions& voting, bool keep_words, VoteScratch* scratch) {
  TwoStageVote vote(model.Dictionaries(), int(model.zones().size()), voting, scratch);
  for (const size_t i : window)
    if (vote.Add(cache->Words(i, keep_words))) break;
  return vote.decision();
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

std::string KnownList(const std::vector<std::string>& known) {
  std::string out;
  for (const std::string& z : known) out += (out.empty() ? "" : ", ") + ("'" + z + "'");
  return out.empty() ? "none" : out;
}

void AddKnown(std::vector<std::string>* known, const std::string& zone) {
  if (!zone.empty() && std::find(known->begin(), known->end(), zone) == known->end()) known->push_back(zone);
}

ProgressOptions SessionProgress(bool show) {
  ProgressOptions po = DefaultProgressOptions();
  po.quiet = po.quiet || !show;
  return po;
}

}  // namespace

OracleAnswerer::OracleAnswerer(const Recording& recording) : recording_(recording) {
  if (!recording.has_zones)
    throw Error((recording.dir / "frames.csv").string() +
                ": field 'zone': missing column; learning without --interactive takes the answers from it");
}

ZoneAnswer OracleAnswerer::Ask(const ZoneQuestion& q, const std::vector<std::string>&) {
  std::string truth;
  for (const FrameRecord& f : recording_.frames)
    if (f.frame == q.frame) truth = f.zone;
  if (truth.empty()) return {ZoneAnswer::Kind::kSkip, ""};
  if (truth == q.guess) return {ZoneAnswer::Kind::kConfirm, ""};
  return {ZoneAnswer::Kind::kZone, truth};
}

StreamAnswerer::StreamAnswerer(std::istream& in, std::ostream& prompt, std::string source, bool retry_on_error)
    : in_(in), prompt_(prompt), source_(std::move(source)), retry_(retry_on_error) {}

ZoneAnswer StreamAnswerer::Parse(const std::string& raw, const ZoneQuestion& q,
                                 const std::vector<std::string>& known) const {
  const std::string answer = Trim(raw);
  const std::string frame = "frame " + std::to_string(q.frame);
  if (answer.empty())
    ThrowAt(source_, line_, "answer", "empty answer for " + frame + ": type y, the right zone's name, or - to skip");
  if (answer == "-") return {ZoneAnswer::Kind::kSkip, ""};
  if (answer == "y" || answer == "Y" || answer == "yes") {
    if (q.guess.empty())
      ThrowAt(source_, line_, "answer", "'" + answer + "' for " + frame +
                                            ", which has no guess to confirm: give the zone's name (known: " +
                                            KnownList(known) + ")");
    return {ZoneAnswer::Kind::kConfirm, ""};
  }
  if (answer == q.guess) return {ZoneAnswer::Kind::kConfirm, ""};
  if (std::find(known.begin(), known.end(), answer) == known.end())
    ThrowAt(source_, line_, "answer", "unknown zone '" + answer + "' for " + frame + " (known: " + KnownList(known) +
                                          "; a new zone is named with --zone)");
  return {ZoneAnswer::Kind::kZone, answer};
}

ZoneAnswer StreamAnswerer::Ask(const ZoneQuestion& q, const std::vector<std::string>& known) {
  for (;;) {
    prompt_ << "frame " << q.frame << " (" << q.image << "): "
            << (q.guess.empty() ? "no decision" : "is this '" + q.guess + "'?") << " [y / zone name / -] "
            << std::flush;
    std::string line;
    if (!std::getline(in_, line))
      ThrowAt(source_, line_ + 1, "answer",
              "end of input before the answer for frame " + std::to_string(q.frame) + "; nothing was written");
    ++line_;
    if (!retry_) return Parse(line, q, known);
    try {
      return Parse(line, q, known);
    } catch (const Error& e) {
      prompt_ << e.detail() << "\n";
    }
  }
}

void LearnOptions::Check() const {
  voting.Check();
  CheckOption(every >= 1 && every <= 100000, "LearnOptions", "every", "must be in 1..100000", every);
}

void EvaluateOptions::Check() const {
  voting.Check();
  CheckOption(every >= 1 && every <= 100000, "EvaluateOptions", "every", "must be in 1..100000", every);
}

LearnReport LearnZones(const Recording& recording, ZoneModel* model, ZoneAnswerer* answerer,
                       const LearnOptions& options) {
  options.Check();
  std::vector<std::string> known = model->zones();
  for (const FrameRecord& f : recording.frames) AddKnown(&known, f.zone);
  for (const std::string& z : options.extra_zones) AddKnown(&known, z);
  FrameCache cache(recording, *model);
  VoteScratch scratch;
  LearnReport report;
  const size_t n = recording.frames.size();
  Progress progress("zones learn", long((n + size_t(options.every) - 1) / size_t(options.every)),
                    SessionProgress(options.progress));
  for (size_t k = 0; k < n; k += size_t(options.every)) {
    cache.DropBefore(k);
    const std::vector<size_t> window = WindowFrames(k, n, options.voting);
    const ZoneDecision d = Localize(*model, &cache, window, options.voting, false, &scratch);
    ZoneQuestion q{recording.frames[k].frame, recording.ImagePath(k).string(),
                   d.zone >= 0 ? model->zones()[size_t(d.zone)] : "", d.quality, d.images_used};
    const ZoneAnswer a = answerer->Ask(q, known);
    ++report.questions;
    progress.Advance();
    if (a.kind == ZoneAnswer::Kind::kSkip) {
      ++report.skipped;
      continue;
    }
    if (a.kind == ZoneAnswer::Kind::kConfirm) {
      ++report.confirmed;
      continue;
    }
    ++(d.zone >= 0 ? report.corrected : report.undecided);
    const int zone = model->AddZone(a.zone);
    std::vector<const ImageFeatures*> images;
    for (int i = 0; i < d.images_used; ++i) images.push_back(&cache.Features(window[size_t(i)]));
    report.new_words += model->Learn(images, zone).new_words;
    report.images_learned += d.images_used;
  }
  progress.Finish();
  return report;
}

std::vector<ZoneResult> EvaluateZones(const Recording& recording, const ZoneModel& model,
                                      const EvaluateOptions& options) {
  options.Check();
  FrameCache cache(recording, model);
  VoteScratch scratch;
  std::vector<ZoneResult> results;
  const size_t n = recording.frames.size();
  Progress progress("zones eval", long((n + size_t(options.every) - 1) / size_t(options.every)),
                    SessionProgress(options.progress));
  for (size_t k = 0; k < n; k += size_t(options.every)) {
    cache.DropBefore(k);
    const ZoneDecision d = Localize(model, &cache, WindowFrames(k, n, options.voting), options.voting, true, &scratch);
    results.push_back({recording.frames[k].frame, recording.frames[k].zone,
                       d.zone >= 0 ? model.zones()[size_t(d.zone)] : "", d.quality, d.images_used});
    progress.Advance();
  }
  progress.Finish();
  return results;
}

std::string ZoneResultsCsv(const std::vector<ZoneResult>& results) {
  CsvWriter csv({"frame", "truth", "predicted", "quality", "images_used"});
  for (const ZoneResult& r : results)
    csv.AddRow({std::to_string(r.frame), r.truth, r.predicted, FormatFixed(r.quality, 4), std::to_string(r.images_used)});
  return csv.str();
}

long ConfusionMatrix::Total() const {
  long n = 0;
  for (const auto& row : counts)
    for (const long c : row) n += c;
  return n;
}

long ConfusionMatrix::Correct() const {
  long n = 0;
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < columns.size(); ++c)
      if (rows[r] == columns[c]) n += counts[r][c];
  return n;
}

long ConfusionMatrix::Undecided() const {
  long n = 0;
  for (const auto& row : counts) n += row.back();
  return n;
}

ConfusionMatrix ZoneConfusion(const std::vector<ZoneResult>& results, const std::vector<std::string>& model_zones) {
  ConfusionMatrix m;
  m.columns = model_zones;
  m.rows = model_zones;
  for (const ZoneResult& r : results) AddKnown(&m.rows, r.truth);
  m.counts.assign(m.rows.size(), std::vector<long>(m.columns.size() + 1, 0));
  for (const ZoneResult& r : results) {
    if (r.truth.empty()) continue;
    const size_t row = size_t(std::find(m.rows.begin(), m.rows.end(), r.truth) - m.rows.begin());
    const auto col = std::find(m.columns.begin(), m.columns.end(), r.predicted);
    SLOWMARK_CHECK(r.predicted.empty() || col != m.columns.end()) << "prediction '" << r.predicted << "' is no model zone";
    ++m.counts[row][r.predicted.empty() ? m.columns.size() : size_t(col - m.columns.begin())];
  }
  // Rows without a frame (a model zone the recording never visits) are kept: they show as zeros.
  return m;
}

std::string ConfusionText(const ConfusionMatrix& m) {
  size_t w = std::string("truth \\ predicted").size();
  for (const std::string& s : m.rows) w = std::max(w, s.size());
  std::vector<std::string> heads = m.columns;
  heads.push_back("no decision");
  std::ostringstream out;
  out << std::left << std::setw(int(w)) << "truth \\ predicted";
  for (const std::string& h : heads) out << "  " << std::right << std::setw(int(std::max<size_t>(h.size(), 5))) << h;
  out << "\n";
  for (size_t r = 0; r < m.rows.size(); ++r) {
    out << std::left << std::setw(int(w)) << m.rows[r];
    for (size_t c = 0; c < heads.size(); ++c)
      out << "  " << std::right << std::setw(int(std::max<size_t>(heads[c].size(), 5))) << m.counts[r][c];
    out << "\n";
  }
  const double total = double(std::max(1L, m.Total()));
  out << m.Total() << " frames: " << FormatFixed(100 * m.Correct() / total, 1) << " % correct, "
      << FormatFixed(100 * m.Wrong() / total, 1) << " % wrong, " << FormatFixed(100 * m.Undecided() / total, 1)
      << " % no decision\n";
  return out.str();
}

std::string ConfusionCsv(const ConfusionMatrix& m) {
  std::vector<std::string> header = {"truth"};
  header.insert(header.end(), m.columns.begin(), m.columns.end());
  header.push_back("no decision");
  CsvWriter csv(header);
  for (size_t r = 0; r < m.rows.size(); ++r) {
    std::vector<std::string> row = {m.rows[r]};
    for (const long c : m.counts[r]) row.push_back(std::to_string(c));
    csv.AddRow(row);
  }
  return csv.str();
}

}  // namespace slowmark::zones
