#include "localize/localizer.h"

#include "core/error.h"
#include "core/options.h"
#include "localize/fourier_sfa.h"
#include "localize/localization_model.h"
#include "localize/pipeline.h"

namespace slowmark {

void LocalizeOptions::Check() const { CheckOption(batch >= 1, "LocalizeOptions", "batch", "must be >= 1", batch); }

namespace {
std::vector<Estimate> LocalizeFourier(const Recording& test, const std::filesystem::path& model, const ModelManifest& m,
                                      const LocalizeOptions& o) {
  const EstimatorEntry& e = m.estimators.at(0);
  const FourierSfaEstimator est = FourierSfaEstimator::Load(model / e.folder);
  const RowMatrix xy = est.PredictFromFeatures(RecordingFourierFeatures(test, est.options().fourier, o.batch));
  std::vector<Estimate> rows;
  for (size_t i = 0; i < test.frames.size(); ++i)
    rows.push_back({test.frames[i].frame, "fourier-sfa", xy(long(i), 0), xy(long(i), 1), e.weight});
  return rows;
}
}  // namespace

std::vector<Estimate> Localize(const Recording& test, const std::filesystem::path& model, const LocalizeOptions& o) {
  o.Check();
  const ModelManifest m = ReadManifest(model);
  CheckCameraMatches(m, test.info.camera, test.dir.string());
  if (m.method == "fourier-sfa") return LocalizeFourier(test, model, m, o);
  throw Error((model / "model.json").string() + ": field 'method': '" + m.method + "' is not supported by this build");
}

}  // namespace slowmark
