#include "localize/localizer.h"

#include "core/error.h"
#include "core/options.h"
#include <map>
#include <optional>
#include <mutex>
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

// Detect -> view -> SFA -> regress -> fuse, a batch of frames at a time.
std::vector<Estimate> LocalizeLandmarks(const Recording& test, const std::filesystem::path& model, const ModelManifest& m,
                                        const LocalizeOptions& o) {
  const LandmarkDetector detector = LandmarkDetector::Load(model / m.detector_folder);
  std::vector<LandmarkSfaEstimator> estimators;
  std::map<int, size_t> index;
  for (const EstimatorEntry& e : m.estimators) {
    index[e.landmark_id] = estimators.size();
    estimators.push_back(LandmarkSfaEstimator::Load(model / e.folder));
  }
  const bool panorama = test.info.camera.type == CameraModelType::kPanorama;
  std::optional<binary::BinaryPrior> prior;
  std::optional<binary::BinaryPriorTracker> tracker;
  if (o.prior && m.prior_folder.empty())
    throw Error((model / "model.json").string() + ": field 'prior': the model has no binary prior (map with --prior binary)");
  const bool filter_codes = o.filter && o.filter_binary && !m.prior_folder.empty();
  if (o.prior || filter_codes) prior = binary::BinaryPrior::Load(model / m.prior_folder);
  if (o.prior) tracker.emplace(*prior);
  std::optional<EstimateFilter> filter;
  if (o.filter) filter.emplace(o.temporal, filter_codes ? &prior->map() : nullptr);
  FusionOptions fusion = o.fusion;
  if (o.prior) {
    fusion.gate_radius = o.gate_radius;
    fusion.fill_from_prior = true;
  }
  std::vector<Estimate> rows;
  ForEachImageBatch(test, o.batch, [&](size_t first, const std::vector<cv::Mat>& images) {
    // Per landmark: the views of this batch and the frame (index into the batch) of each.
    std::vector<std::vector<cv::Mat>> views(estimators.size());
    std::vector<std::vector<size_t>> owner(estimators.size());
    std::mutex mutex;
    cv::parallel_for_(cv::Range(0, int(images.size())), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k)
        for (const LandmarkDetection& d : detector.Detect(images[size_t(k)])) {
          const auto it = index.find(d.landmark);
          if (it == index.end()) continue;
          const LandmarkSfaEstimator& est = estimators[it->second];
          ViewOptions vo;
          vo.size = est.view_size();
          vo.colour = est.colour();
          cv::Mat view = ExtractView(images[size_t(k)], d.box, est.view_w(), est.view_h(), panorama, vo);
          std::lock_guard<std::mutex> lock(mutex);
          views[it->second].push_back(view);
          owner[it->second].push_back(size_t(k));
        }
    });
    std::vector<std::vector<LandmarkEstimate>> per_frame(images.size());
    std::map<std::pair<size_t, int>, double> support_of;  // (frame in batch, landmark) -> support figure
    for (size_t e = 0; e < estimators.size(); ++e) {
      if (views[e].empty()) continue;
      std::vector<Support> support;
      const RowMatrix xy = estimators[e].Predict(views[e], &support, o.support);
      for (size_t i = 0; i < owner[e].size(); ++i) {
        const double weight = o.expected_error_weights && support[i].expected_error_m > 0
                                  ? WeightFromValidationError(support[i].expected_error_m)
                                  : m.estimators[e].weight;
        LandmarkEstimate le{estimators[e].landmark(), {xy(long(i), 0), xy(long(i), 1)}, weight,
                            !support[i].low_confidence};
        per_frame[owner[e][i]].push_back(le);
        if (!estimators[e].support().empty()) support_of[{owner[e][i], le.landmark}] = support[i].Figure();
      }
    }
    for (size_t k = 0; k < images.size(); ++k) {
      const long frame = test.frames[first + k].frame;
      std::sort(per_frame[k].begin(), per_frame[k].end(),
                [](const LandmarkEstimate& a, const LandmarkEstimate& b) { return a.landmark < b.landmark; });
      const FrameRecord& record = test.frames[first + k];
      const size_t frame_begin = rows.size();
      std::optional<binary::Code> code;
      if (filter_codes) code = prior->Encode(images[k]);
      std::optional<Eigen::Vector2d> prior_xy;
      double prior_weight = 0;
      if (tracker) {  // frames in order: the particle filter is sequential
        // With odometry the tracker needs only the code; share it with the filter's.
        const auto p = code && record.odom ? tracker->Update(*code, record.odom, std::nullopt)
                                           : tracker->Update(images[k], record.odom);
        if (p) {
          prior_xy = p->position;
          prior_weight = 1.0 / std::max(p->spread, 0.1);
          rows.push_back({frame, "prior", p->position.x(), p->position.y(), prior_weight});
        }
      }
      FusionOptions frame_fusion = fusion;
      if (prior_xy && o.prior_votes) frame_fusion.prior_weight = prior_weight;
      if (const auto fused = Fuse(per_frame[k], prior_xy, frame_fusion))
        rows.push_back({frame, "fused", fused->position.x(), fused->position.y(), 1.0, fused->support,
                        fused->low_confidence});
      for (const LandmarkEstimate& le : per_frame[k]) {
        Estimate row{frame, LandmarkEstimatorName(le.landmark), le.position.x(), le.position.y(), le.weight};
        if (const auto it = support_of.find({k, le.landmark}); it != support_of.end()) row.support = it->second;
        row.low_confidence = !le.supported;
        rows.push_back(row);
      }
      if (filter) {  // online: this frame's rows and the frames before it
        const std::vector<Estimate> frame_rows(rows.begin() + long(frame_begin), rows.end());
        if (const auto e = filter->Step(record, frame_rows, code)) rows.push_back(*e);
      }
    }
  }, "localize");
  return rows;
}
}  // namespace

std::vector<Estimate> Localize(const Recording& test, const std::filesystem::path& model, const LocalizeOptions& o) {
  o.Check();
  const ModelManifest m = ReadManifest(model);
  CheckCameraMatches(m, test.info.camera, test.dir.string());
  if (m.method == "fourier-sfa") return LocalizeFourier(test, model, m, o);
  if (m.method == "landmark-sfa") return LocalizeLandmarks(test, model, m, o);
  throw Error((model / "model.json").string() + ": field 'method': '" + m.method + "' is not supported by this build");
}

}  // namespace slowmark
