// DetectorOptions and its parts (landmarks/detector_options.h): the defaults pass Check(), each
// part's Check() refuses what it must and names the part and the field, and the VisitFields
// list names every part once.
#include "landmarks/detector_options.h"

#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>

#include "core/error.h"

namespace slowmark {
namespace {

// The message of the UsageError that `o`'s Check() throws ("" if none).
std::string CheckMessage(const DetectorOptions& o) {
  try {
    o.Check();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(DetectorOptions, DefaultsPassCheck) {
  EXPECT_NO_THROW(DetectorOptions().Check());
  EXPECT_NO_THROW(PyramidOptions().Check());
  EXPECT_NO_THROW(TemplateOptions().Check());
  EXPECT_NO_THROW(ContextOptions().Check());
  EXPECT_NO_THROW(RefinementOptions().Check());
  EXPECT_NO_THROW(RowPriorOptions().Check());
  EXPECT_NO_THROW(PositiveOptions().Check());
  EXPECT_NO_THROW(MiningOptions().Check());
  EXPECT_NO_THROW(CalibrationOptions().Check());
}

TEST(DetectorOptions, EachPartRefusesItsBadValuesByName) {
  const std::vector<std::pair<std::function<void(DetectorOptions*)>, std::string>> cases = {
      {[](DetectorOptions* o) { o->pyramid.cell = 1; }, "DetectorOptions.pyramid.cell: must be 2..16 px (got 1)"},
      {[](DetectorOptions* o) { o->pyramid.stretch = {1.5, 2}; }, "DetectorOptions.pyramid.stretch: must start with 1"},
      {[](DetectorOptions* o) { o->pyramid.stretch = {1, 2, 2}; }, "DetectorOptions.pyramid.stretch: must increase"},
      {[](DetectorOptions* o) { o->template_size.max_cells = 20; }, "DetectorOptions.template.max_cells"},
      {[](DetectorOptions* o) { o->template_size.min_cells = 5000; }, "DetectorOptions.template.min_cells"},
      {[](DetectorOptions* o) { o->context.factors = {}; }, "DetectorOptions.context.factors"},
      {[](DetectorOptions* o) { o->context.factors = {1.5, 1.25}; }, "DetectorOptions.context.factors: must increase"},
      {[](DetectorOptions* o) {
         o->context.factors = {1.25, 1.5};
         o->context.widths = {1};  // one per factor
       },
       "DetectorOptions.context.widths: must be empty or have one per factor"},
      {[](DetectorOptions* o) { o->context.widths = {0.8}; }, "DetectorOptions.context.widths: must each be in [1, 3]"},
      {[](DetectorOptions* o) { o->context.above_camera = 0.5; }, "DetectorOptions.context.above_camera"},
      {[](DetectorOptions* o) { o->context.far_validation_scales = {1}; }, "DetectorOptions.context.far_validation"},
      {[](DetectorOptions* o) { o->refinement.steps = 9; }, "DetectorOptions.refinement.steps: must be 0..8"},
      {[](DetectorOptions* o) { o->row_prior.min_tolerance = 0; }, "DetectorOptions.row_prior.min_tolerance"},
      {[](DetectorOptions* o) { o->positives.occluded = -1; }, "DetectorOptions.positives.occluded: must be 0..16"},
      {[](DetectorOptions* o) { o->positives.augment_scales = {0.05}; }, "DetectorOptions.positives.augment_scales"},
      {[](DetectorOptions* o) { o->mining.negative_iou = 0.7; }, "DetectorOptions.mining.negative_iou"},
      {[](DetectorOptions* o) { o->mining.hard_rounds = -1; }, "DetectorOptions.mining.hard_rounds: must be 0..1000"},
      {[](DetectorOptions* o) { o->calibration.validation_every = 1; }, "DetectorOptions.calibration.validation_every"},
      {[](DetectorOptions* o) { o->calibration.threshold_quantile = 0; }, "DetectorOptions.calibration.threshold"},
      {[](DetectorOptions* o) { o->svm.c = 0; }, "LinearSvmOptions.c"},
      {[](DetectorOptions* o) { o->threads = -1; }, "DetectorOptions.threads"},
  };
  for (const auto& [edit, needle] : cases) {
    DetectorOptions o;
    edit(&o);
    const std::string message = CheckMessage(o);
    EXPECT_NE(message.find(needle), std::string::npos) << "wanted '" << needle << "' in '" << message << "'";
  }
  DetectorOptions widths;  // a width per factor, each >= 1: accepted
  widths.context.factors = {1.25, 1.5};
  widths.context.widths = {1, 1.2};
  EXPECT_EQ(CheckMessage(widths), "");
}

TEST(DetectorOptions, TheFieldListNamesEachPartOnceAndLeavesThreadsOut) {
  DetectorOptions o;
  std::multiset<std::string> names;
  VisitFields(o, [&](const char* name, auto&) { names.insert(name); });
  const std::multiset<std::string> want = {"pyramid", "template",      "context", "refinement",
                                           "row_prior", "positives",   "mining",  "calibration",
                                           "anchor_boards", "svm", "random_seed"};
  EXPECT_EQ(names, want);
  int pyramid_fields = 0;
  VisitFields(o.pyramid, [&](const char*, auto&) { ++pyramid_fields; });
  EXPECT_EQ(pyramid_fields, 11);
}

}  // namespace
}  // namespace slowmark
