#include "localize/localizer.h"

#include "core/error.h"
#include "core/options.h"
#include <algorithm>
#include <map>
#include <optional>
#include <opencv2/core/utility.hpp>

#include "landmarks/detector.h"
#include "landmarks/views.h"
#include "localize/fourier_sfa.h"
#include "localize/binary/binary_prior.h"
#include "localize/filtered_estimates.h"
#include "localize/fusion.h"
#include "localize/landmark_sfa.h"
#include "localize/localization_model.h"
#include "localize/pipeline.h"

namespace slowmark {

void LocalizeOptions::Check() const {
  CheckOption(batch >= 1 && batch <= 100000, "LocalizeOptions", "batch", "must be 1..100000", batch);
  CheckOption(gate_radius > 0, "LocalizeOptions", "gate_radius", "must be > 0 m", gate_radius);
  support.Check();
  fusion.Check();
  geometry.Check();
  temporal.Check();
}

namespace {
std::vector<Estimate> LocalizeFourier(const Recording& test, const std::filesystem::path& model, const ModelManifest& m,
                                      const LocalizeOptions& o) {
  const EstimatorEntry& e = m.estimators.at(0);
  const FourierSfaEstimator est = FourierSfaEstimator::Load(model / e.folder);
  const RowMatrix xy = est.PredictFromFeatures(RecordingFourierFeatures(test, est.options().fourier, o.batch));
  std::vector<Estimate> rows;
  for (size_t i = 0; i < test.frames.size(); ++i)
    rows.push_back({test.frames[i].frame, "fourier-sfa", xy(long(i), 0), xy(long(i), 1), e.weight});
  if (o.filter) {  // frame k's filtered row uses the rows of frames <= k only
    const std::vector<Estimate> filtered = FilterEstimates(test, rows, o.temporal);
    rows.insert(rows.end(), filtered.begin(), filtered.end());
  }
  return rows;
}

// The landmark views of one batch of frames: per estimator, its views and the frame (index
// into the batch) each came from.
struct BatchViews {
  std::vector<std::vector<cv::Mat>> views;
  std::vector<std::vector<size_t>> owner;
  std::vector<std::vector<Box>> boxes;  // the detected box of each view
};

// The landmark estimates of one frame, and each one's support figure (landmark id -> figure;
// absent for estimators without a support model).
struct FrameLandmarks {
  std::vector<LandmarkEstimate> estimates;
  std::map<int, double> support;
  std::vector<SeenLandmark> seen;  // the landmarks with a geometry, and their boxes
};

// Detect -> view -> SFA -> regress -> fuse, a batch of frames at a time; then the prior and the
// filter, frame by frame in order.
class LandmarkLocalizer {
 public:
  LandmarkLocalizer(const Recording& test, const std::filesystem::path& model, const ModelManifest& m,
                    const LocalizeOptions& o)
      : test_(test), manifest_(m), options_(o), detector_(LandmarkDetector::Load(model / m.detector_folder)) {
    for (const EstimatorEntry& e : m.estimators) {
      index_[e.landmark_id] = estimators_.size();
      estimators_.push_back(LandmarkSfaEstimator::Load(model / e.folder));
    }
    if (o.prior && m.prior_folder.empty())
      throw Error((model / "model.json").string() +
                  ": field 'prior': the model has no binary prior (map with --prior binary)");
    filter_codes_ = o.filter && o.filter_binary && !m.prior_folder.empty();
    if (o.prior || filter_codes_) prior_ = binary::BinaryPrior::Load(model / m.prior_folder);
    if (o.prior) tracker_.emplace(*prior_);
    if (o.filter) filter_.emplace(o.temporal, filter_codes_ ? &prior_->map() : nullptr);
    fusion_ = o.fusion;
    if (o.prior) {
      fusion_.gate_radius = o.gate_radius;
      fusion_.fill_from_prior = true;
    }
  }

  std::vector<Estimate> Run() {
    ForEachImageBatch(test_, options_.batch, [&](size_t first, const std::vector<cv::Mat>& images) {
      const std::vector<FrameLandmarks> landmarks = EstimateLandmarks(CutViews(images), images.size());
      for (size_t k = 0; k < images.size(); ++k) FrameRows(test_.frames[first + k], images[k], landmarks[k]);
    }, "localize");
    return std::move(rows_);
  }

 private:
  // In frame order, and within a frame in the detector's order, whatever the threads do: the
  // estimates are the same bytes on every run.
  BatchViews CutViews(const std::vector<cv::Mat>& images) const {
    const bool panorama = test_.info.camera.type == CameraModelType::kPanorama;
    struct Cut {
      size_t estimator;
      cv::Mat view;
      Box box;
    };
    std::vector<std::vector<Cut>> per_frame(images.size());
    cv::parallel_for_(cv::Range(0, int(images.size())), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k)
        for (const LandmarkDetection& d : detector_.Detect(images[size_t(k)])) {
          const auto it = index_.find(d.landmark);
          if (it == index_.end()) continue;
          const LandmarkSfaEstimator& est = estimators_[it->second];
          ViewOptions vo;
          vo.size = est.view_size();
          vo.colour = est.colour();
          per_frame[size_t(k)].push_back(
              {it->second, ExtractView(images[size_t(k)], d.box, est.view_w(), est.view_h(), panorama, vo), d.box});
        }
    });
    BatchViews b{std::vector<std::vector<cv::Mat>>(estimators_.size()),
                 std::vector<std::vector<size_t>>(estimators_.size()), std::vector<std::vector<Box>>(estimators_.size())};
    for (size_t k = 0; k < per_frame.size(); ++k)
      for (Cut& c : per_frame[k]) {
        b.views[c.estimator].push_back(std::move(c.view));
        b.owner[c.estimator].push_back(k);
        b.boxes[c.estimator].push_back(c.box);
      }
    return b;
  }

  // Each estimator on its views; per frame of the batch its estimates, sorted by landmark.
  std::vector<FrameLandmarks> EstimateLandmarks(const BatchViews& b, size_t frames) const {
    std::vector<FrameLandmarks> out(frames);
    for (size_t e = 0; e < estimators_.size(); ++e) {
      if (b.views[e].empty()) continue;
      std::vector<Support> support;
      const RowMatrix xy = estimators_[e].Predict(b.views[e], &support, options_.support);
      for (size_t i = 0; i < b.owner[e].size(); ++i) {
        FrameLandmarks& f = out[b.owner[e][i]];
        f.estimates.push_back({estimators_[e].landmark(), {xy(long(i), 0), xy(long(i), 1)},
                               manifest_.estimators[e].weight, !support[i].low_confidence,
                               support[i].expected_error_m});
        if (!estimators_[e].support().empty()) f.support[estimators_[e].landmark()] = support[i].Figure();
        if (estimators_[e].geometry()) f.seen.push_back({&*estimators_[e].geometry(), b.boxes[e][i]});
      }
    }
    for (FrameLandmarks& f : out)
      std::sort(f.estimates.begin(), f.estimates.end(),
                [](const LandmarkEstimate& a, const LandmarkEstimate& b) { return a.landmark < b.landmark; });
    return out;
  }

  // The rows of one frame: prior, fused, landmark/<id>, filtered.
  void FrameRows(const FrameRecord& record, const cv::Mat& image, const FrameLandmarks& landmarks) {
    const size_t frame_begin = rows_.size();
    std::optional<binary::Code> code;
    if (filter_codes_) code = prior_->Encode(image);
    FusionOptions frame_fusion = fusion_;
    std::optional<Eigen::Vector2d> prior_xy;
    if (tracker_) {  // frames in order: the particle filter is sequential
      // With odometry the tracker needs only the code; share it with the filter's.
      const auto p = code && record.odom ? tracker_->Update(*code, record.odom, std::nullopt)
                                         : tracker_->Update(image, record.odom);
      if (p) {
        prior_xy = p->position;
        const double prior_weight = 1.0 / std::max(p->spread, 0.1);
        rows_.push_back({record.frame, "prior", p->position.x(), p->position.y(), prior_weight});
        if (options_.prior_votes) frame_fusion.prior_weight = prior_weight;
      }
    }
    if (const auto fused = Fuse(landmarks.estimates, prior_xy, frame_fusion))
      rows_.push_back({record.frame, "fused", fused->position.x(), fused->position.y(), 1.0, fused->support,
                       fused->low_confidence || !GeometryHolds(fused->position, landmarks)});
    for (const LandmarkEstimate& le : landmarks.estimates) {
      Estimate row{record.frame, LandmarkEstimatorName(le.landmark), le.position.x(), le.position.y(), le.weight};
      if (const auto it = landmarks.support.find(le.landmark); it != landmarks.support.end()) row.support = it->second;
      row.low_confidence = !le.supported;
      if (le.expected_error_m > 0) row.expected_error_m = le.expected_error_m;
      rows_.push_back(row);
    }
    if (filter_) {  // online: this frame's rows and the frames before it
      const std::vector<Estimate> frame_rows(rows_.begin() + long(frame_begin), rows_.end());
      if (const auto e = filter_->Step(record, frame_rows, code)) rows_.push_back(*e);
    }
  }

  // Whether the landmarks' boxes agree with a robot at `xy` (localize/landmark_geometry.h);
  // true when the check is off or no seen landmark has a geometry.
  bool GeometryHolds(const Eigen::Vector2d& xy, const FrameLandmarks& landmarks) const {
    if (!options_.geometry.enabled || landmarks.seen.empty()) return true;
    return CheckGeometry(xy, landmarks.seen, test_.info, options_.geometry).consistent;
  }

  const Recording& test_;
  const ModelManifest& manifest_;
  const LocalizeOptions& options_;
  const LandmarkDetector detector_;
  std::vector<LandmarkSfaEstimator> estimators_;
  std::map<int, size_t> index_;
  bool filter_codes_ = false;
  std::optional<binary::BinaryPrior> prior_;
  std::optional<binary::BinaryPriorTracker> tracker_;
  std::optional<EstimateFilter> filter_;
  FusionOptions fusion_;
  std::vector<Estimate> rows_;
};

}  // namespace

std::vector<Estimate> Localize(const Recording& test, const std::filesystem::path& model, const LocalizeOptions& o) {
  o.Check();
  const ModelManifest m = ReadManifest(model);
  CheckCameraMatches(m, test.info.camera, test.dir.string());
  if (m.method == "fourier-sfa") return LocalizeFourier(test, model, m, o);
  if (m.method == "landmark-sfa") return LandmarkLocalizer(test, model, m, o).Run();
  throw Error((model / "model.json").string() + ": field 'method': '" + m.method + "' is not supported by this build");
}

}  // namespace slowmark
