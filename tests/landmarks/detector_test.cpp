// The landmark detector trained on a synthetic recording (also across the seam), with its model
// files.
#include "landmarks/detector.h"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/error.h"
#include "core/model_folder.h"
#include "core/typed_arrays.h"
#include "landmarks/detector_io.h"
#include "core/progress.h"
#include "tests/core/test_dir.h"
#include "tests/landmarks/synthetic.h"

namespace slowmark {
namespace {

using testing::SyntheticScene;

class DetectorTest : public testing::TempDirTest {
 protected:
  static DetectorOptions Options() {
    DetectorOptions o;
    DefaultProgressOptions().quiet = true;
    o.threads = 2;
    o.mining.frames = 20;
    return o;
  }
  // Two detectors with the same models on a test recording: their boxes' mean IoU against the
  // truth, and in how many frames b's box is closer to it than a's. Scores must be equal.
  struct BoxComparison {
    double iou_a = 0, iou_b = 0;
    int b_better = 0;
  };
  static BoxComparison CompareBoxes(const LandmarkDetector& a, const LandmarkDetector& b, const Recording& rec,
                                    const SyntheticScene& scene) {
    BoxComparison out;
    const double n = double(rec.frames.size());
    for (size_t i = 0; i < rec.frames.size(); ++i) {
      const cv::Mat image = rec.LoadImage(i);
      const Box truth = testing::TargetBox(scene, int(i));
      const auto da = a.DetectBest(image), db = b.DetectBest(image);
      EXPECT_EQ(da.size(), 1u);
      EXPECT_EQ(db.size(), 1u);
      if (da.size() != 1 || db.size() != 1) continue;
      EXPECT_EQ(da[0].score, db[0].score);  // the refinement moves the box only
      const double ia = IoU(da[0].box, truth, scene.width), ib = IoU(db[0].box, truth, scene.width);
      out.iou_a += ia / n;
      out.iou_b += ib / n;
      out.b_better += ib > ia;
    }
    return out;
  }
};

// The template's area follows the lower quartile of the training boxes, in cells of template.cell_px.
TEST(DetectorOptions, TemplateCellsFollowTheLabels) {
  DetectorOptions o;  // template: cell_px 6, min_cells 30, max_cells 48
  // Boxes of 30 × 36 px (30 cells of 36 px²) and smaller: the least area.
  EXPECT_EQ(TemplateCells({100, 200, 1080, 1080}, o), 30);
  // The lower quartile (the 2nd of 5) is 40 × 36 px².
  EXPECT_EQ(TemplateCells({100, 1440, 1500, 1600, 1e5}, o), 40);
  EXPECT_EQ(TemplateCells({1440, 1e5, 1e5, 1e5, 1e5, 1e5, 1e5, 1e5}, o), 48);  // capped
  o.template_size.cell_px = 4;  // finer cells: more of them
  EXPECT_EQ(TemplateCells({100, 640, 800, 900, 1e5}, o), 40);
  o.template_size.max_cells = o.template_size.min_cells;  // the earlier behaviour: one size for all
  EXPECT_EQ(TemplateCells({100, 1440, 1500, 1600, 1e5}, o), 30);
  o.template_size.max_cells = 20;  // below the least
  EXPECT_THROW(o.Check(), UsageError);
}

TEST_F(DetectorTest, FindsTheTargetWithoutTheAnchorAndAcrossTheSeam) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  const std::vector<LabelRow> labels = testing::SyntheticLabels(train);
  TrainReport report;
  const LandmarkDetector det = TrainDetector(rec, labels, {}, Options(), &report);
  ASSERT_EQ(det.models().size(), 1u);
  EXPECT_GT(det.models()[0].validation_recall, 0.7);
  // Test: other clutter, no anchor, the target sweeping over the seam.
  SyntheticScene test;
  test.frames = 16;
  test.x0 = 380;
  test.speed = 7;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  int correct = 0, accepted = 0, seam = 0;
  for (size_t i = 0; i < test_rec.frames.size(); ++i) {
    const Box truth = testing::TargetBox(test, int(i));
    const auto found = det.DetectBest(test_rec.LoadImage(i));
    ASSERT_EQ(found.size(), 1u);
    accepted += found[0].accepted;
    const bool ok = found[0].accepted && IoU(found[0].box, truth, test.width) >= 0.5;
    correct += ok;
    seam += ok && truth.x + truth.w > test.width;
  }
  EXPECT_GE(correct, 14);
  EXPECT_GE(seam, 2);
  EXPECT_GE(accepted, correct);
}

// An oblique view (the target 2.6 times narrower than in training) is found with its narrow
// box on a stretched level; without stretched levels the box stays too wide (IoU < 0.5).
TEST_F(DetectorTest, StretchedLevelsFindNarrowViews) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  const std::vector<LabelRow> labels = testing::SyntheticLabels(train);
  SyntheticScene test;
  test.frames = 16;
  test.aspect = 1.4 / 2.6;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  auto found_narrow = [&](const DetectorOptions& o) {
    const LandmarkDetector det = TrainDetector(rec, labels, {}, o);
    int correct = 0;
    for (size_t i = 0; i < test_rec.frames.size(); ++i) {
      const auto found = det.DetectBest(test_rec.LoadImage(i));
      correct += !found.empty() && IoU(found[0].box, testing::TargetBox(test, int(i)), test.width) >= 0.5;
    }
    return correct;
  };
  DetectorOptions stretched = Options();
  stretched.pyramid.stretch = {1, 1.6, 2.6};
  stretched.pyramid.stretch_scale_every = 1;
  DetectorOptions plain = Options();
  plain.pyramid.stretch = {1};
  EXPECT_GE(found_narrow(stretched), 12);
  EXPECT_EQ(found_narrow(plain), 0);
  // A stretch above max_search_stretch shapes training only: detection never builds its
  // levels, so the narrow view is missed again (without the box refinement, which searches
  // around the best window up to the largest trained stretch: next test).
  DetectorOptions training_only = stretched;
  training_only.pyramid.max_search_stretch = 1;
  training_only.refinement.steps = 0;
  EXPECT_EQ(found_narrow(training_only), 0);
}

// The box refinement: a target whose size and aspect fall between the pyramid's levels
// (stretched levels at every second scale) gets a box closer to it, with the same score.
TEST_F(DetectorTest, RefinementFitsBoxesBetweenPyramidLevels) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  SyntheticScene test;
  test.frames = 16;
  test.aspect = 1.4 / 2.2;  // between stretches 1.8 and 3.2
  test.min_h = 20;           // and heights between the stretched levels' scales (every second one)
  test.max_h = 40;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  DetectorOptions o = Options();
  o.pyramid.stretch = {1, 1.8, 3.2};
  o.context.factors = {1};  // the template's box is the target's
  o.refinement.steps = 0;
  o.template_size.max_cells = o.template_size.min_cells;  // the coarse 30-cell template of a small, far landmark
  const LandmarkDetector coarse = TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
  DetectorOptions refined_options = coarse.options();
  refined_options.refinement.steps = 3;
  const LandmarkDetector refined(refined_options, coarse.camera(), coarse.models());
  const BoxComparison c = CompareBoxes(coarse, refined, test_rec, test);
  EXPECT_GT(c.iou_b, c.iou_a + 0.04) << "coarse " << c.iou_a << ", refined " << c.iou_b;
  EXPECT_GE(c.b_better, 10);
}

// Sub-cell refinement: targets placed at fractions of a cell get boxes closer to them than the
// refinement's grid box, with the same score.
TEST_F(DetectorTest, SubcellRefinementTightensBoxes) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  SyntheticScene test;
  test.frames = 16;
  test.x0 = 101.7;
  test.speed = 7.3;  // left edges at every fraction of a cell
  test.min_h = 22;
  test.max_h = 38;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  DetectorOptions o = Options();
  o.context.factors = {1};  // the template's box is the target's
  const LandmarkDetector subcell = TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
  ASSERT_TRUE(subcell.options().refinement.subcell);  // the default
  DetectorOptions grid_options = subcell.options();
  grid_options.refinement.subcell = false;
  const LandmarkDetector grid(grid_options, subcell.camera(), subcell.models());
  const BoxComparison c = CompareBoxes(grid, subcell, test_rec, test);
  EXPECT_GT(c.iou_b, c.iou_a + 0.02) << "grid " << c.iou_a << ", sub-cell " << c.iou_b;
  EXPECT_GE(c.b_better, 10);
}

// A landmark wholly above the camera's height (its boxes' row prior says so) gets
// context_above_camera; one reaching below it, and every landmark with the option off, gets
// `contexts`.
TEST_F(DetectorTest, ContextAboveCameraFollowsTheRowPrior) {
  SyntheticScene level, above;
  level.frames = above.frames = 20;
  above.horizon = 80;
  above.rise = 0.8;  // centres 0.8 box heights above the horizon row: bottoms above it
  const Recording level_rec = testing::MakeSyntheticRecording(root_ / "level", level, true, 1);
  const Recording above_rec = testing::MakeSyntheticRecording(root_ / "above", above, true, 2);
  DetectorOptions o = Options();
  o.mining.hard_rounds = 1;
  o.context.factors = {1.25};
  o.context.above_camera = 1.5;
  EXPECT_EQ(TrainDetector(level_rec, testing::SyntheticLabels(level), {}, o).models()[0].context, 1.25);
  const LandmarkModel m = TrainDetector(above_rec, testing::SyntheticLabels(above), {}, o).models()[0];
  EXPECT_EQ(m.context, 1.5);
  EXPECT_EQ(m.context_width, 1.5);
  EXPECT_LT(m.prior_b + 0.5 / m.context, 0);  // its boxes' lower edges lie above the horizon row
  o.context.above_camera = 0;
  EXPECT_EQ(TrainDetector(above_rec, testing::SyntheticLabels(above), {}, o).models()[0].context, 1.25);
}

// Occluded positives: a target with its left 45 % hidden behind clutter is found with its
// whole box more often when training also saw copies with part of it hidden.
TEST_F(DetectorTest, OccludedPositivesFindPartlyHiddenTargets) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  SyntheticScene test;
  test.frames = 48;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  long positives[2] = {0, 0};
  auto found_hidden = [&](int occluded_positives, bool relative_brightness) {
    DetectorOptions o = Options();
    o.positives.occluded = occluded_positives;
    o.pyramid.relative_brightness = relative_brightness;
    const LandmarkDetector det = TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
    positives[occluded_positives > 0] = det.models()[0].positives;
    int correct = 0;
    for (size_t i = 0; i < test_rec.frames.size(); ++i) {
      cv::Mat image = test_rec.LoadImage(i);
      const Box truth = testing::TargetBox(test, int(i));
      // Its left 45 % hidden (a trunk in front) behind background and clutter of the same rows,
      // 100 px to the left.
      const int y0 = int(truth.y) - 4, y1 = int(truth.y + truth.h) + 4, w = int(0.45 * truth.w);
      for (int c = int(truth.x); c < int(truth.x) + w; ++c) {
        const int at = (c + image.cols) % image.cols, from = (c - 100 + 2 * image.cols) % image.cols;
        image(cv::Range(y0, y1), cv::Range(from, from + 1)).copyTo(image(cv::Range(y0, y1), cv::Range(at, at + 1)));
      }
      const auto found = det.DetectBest(image);
      correct += !found.empty() && found[0].accepted && IoU(found[0].box, truth, test.width) >= 0.5;
    }
    return correct;
  };
  // With the absolute brightness (S / 768) the hidden half changes the colour values enough that
  // only the occluded positives find the targets.
  const int without = found_hidden(0, false), with = found_hidden(2, false);
  EXPECT_GE(with, 26) << "without " << without;
  EXPECT_GE(with, without + 4);
  // The relative brightness (the default since 2026-12-21) finds them without occluded positives
  // (48 of 48 when measured; 39 with them): the patch hiding them is of the same rows' scene.
  EXPECT_GE(found_hidden(0, true), 40);
  // The target reaches below the camera's height (its centre row does not move with its size):
  // two occluded copies per training frame, each also at one far scale.
  EXPECT_GT(positives[1], positives[0] + 3 * 32);
}

// With context the template covers the label grown about its centre; the detected boxes are
// the landmark's own (shrunk back), and each landmark keeps the candidate context with the best
// far validation score.
TEST_F(DetectorTest, ContextTemplatesGiveTheLandmarksOwnBoxes) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  SyntheticScene test;
  test.frames = 12;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  DetectorOptions o = Options();
  o.context.factors = {1.6};
  const LandmarkDetector det = TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
  EXPECT_EQ(det.models()[0].context, 1.6);
  EXPECT_GT(det.models()[0].far_recall, 0.5);
  int correct = 0;
  for (size_t i = 0; i < test_rec.frames.size(); ++i) {
    const auto found = det.DetectBest(test_rec.LoadImage(i));
    ASSERT_EQ(found.size(), 1u);
    correct += IoU(found[0].box, testing::TargetBox(test, int(i)), test.width) >= 0.5;  // 0.39 when not shrunk
  }
  EXPECT_GE(correct, 10);
  o.context.factors = {1, 1.6};
  const LandmarkModel chosen = TrainDetector(rec, testing::SyntheticLabels(train), {}, o).models()[0];
  EXPECT_TRUE(chosen.context == 1 || chosen.context == 1.6);
  EXPECT_GE(chosen.far_score, det.models()[0].far_score);  // the better of the two
  EXPECT_LE(chosen.far_score, 1.0);
}

// A context in height only: the template is taller than the label by the factor and as wide,
// so its aspect is the grown boxes'; the detected boxes are still the landmark's own.
TEST_F(DetectorTest, HeightOnlyContextKeepsTheLabelsWidth) {
  SyntheticScene train;
  train.frames = 40;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  SyntheticScene test;
  test.frames = 12;
  const Recording test_rec = testing::MakeSyntheticRecording(root_ / "test", test, false, 99);
  DetectorOptions o = Options();
  o.context.factors = {1.6};
  const LandmarkModel both = TrainDetector(rec, testing::SyntheticLabels(train), {}, o).models()[0];
  o.context.widths = {1};
  const LandmarkDetector det = TrainDetector(rec, testing::SyntheticLabels(train), {}, o);
  const LandmarkModel& m = det.models()[0];
  EXPECT_EQ(m.context, 1.6);
  EXPECT_EQ(m.context_width, 1.0);
  EXPECT_EQ(m.max_box_h, both.max_box_h);  // the heights grow as before
  const double aspect_both = double(both.cells_w) / both.cells_h, aspect = double(m.cells_w) / m.cells_h;
  EXPECT_LT(aspect, aspect_both / 1.3) << both.cells_w << "x" << both.cells_h << " vs " << m.cells_w << "x" << m.cells_h;
  int correct = 0;
  for (size_t i = 0; i < test_rec.frames.size(); ++i) {
    const auto found = det.DetectBest(test_rec.LoadImage(i));
    ASSERT_EQ(found.size(), 1u);
    const Box truth = testing::TargetBox(test, int(i));
    // 0.67-0.84 here; a box shrunk in width too would be at most 1 / 1.6 = 0.63 of the truth.
    correct += IoU(found[0].box, truth, test.width) >= 0.65;
  }
  EXPECT_GE(correct, 10);
}

// The threshold is calibrated on the held-out frames of those trained on plus labelled
// frames left out of training, up to calibration_frames in all.
// Each pyramid level covers only the rows its models search, but its rows and cell grid are
// the whole image's: a model finds the same boxes with the same scores alone or with others.
TEST_F(DetectorTest, ModelsScoreAloneAsWithOthers) {
  SyntheticScene train;
  train.frames = 30;
  train.height = 240;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "train", train, true, 1);
  std::vector<LabelRow> labels = testing::SyntheticLabels(train, 0);
  for (LabelRow l : testing::SyntheticLabels(train, 1)) {  // a second landmark: a flatter region below the target
    l.box.y += 1.5 * l.box.h;
    l.box.h *= 0.6;
    labels.push_back(l);
  }
  DetectorOptions o = Options();
  o.mining.hard_rounds = 1;
  const LandmarkDetector both = TrainDetector(rec, labels, {}, o);
  ASSERT_EQ(both.models().size(), 2u);
  ASSERT_NE(both.models()[0].cells_h, both.models()[1].cells_h);
  const LandmarkDetector alone(both.options(), both.camera(), {both.models()[0]});
  for (size_t i = 0; i < rec.frames.size(); i += 3) {
    const cv::Mat image = rec.LoadImage(i);
    const auto a = both.DetectBest(image), b = alone.DetectBest(image);
    ASSERT_EQ(a.size(), 2u);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(a[0].landmark, b[0].landmark);
    EXPECT_EQ(a[0].score, b[0].score) << "frame " << i;
    EXPECT_EQ(a[0].box.y, b[0].box.y) << "frame " << i;
  }
}

TEST_F(DetectorTest, CalibratesOnLabelledFramesLeftOutOfTraining) {
  SyntheticScene s;
  s.frames = 30;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "rec", s, true, 4);
  const std::vector<LabelRow> labels = testing::SyntheticLabels(s);
  DetectorOptions o = Options();
  o.mining.hard_rounds = 0;
  o.positives.max_frames = 10;  // 8 trained on, 2 held out
  o.calibration.frames = 0;
  EXPECT_EQ(TrainDetector(rec, labels, {}, o).models()[0].validation_frames, 2);
  o.calibration.frames = 12;
  EXPECT_EQ(TrainDetector(rec, labels, {}, o).models()[0].validation_frames, 12);
  o.calibration.frames = 100;  // only 20 labelled frames are left out of training
  const LandmarkDetector det = TrainDetector(rec, labels, {}, o);
  EXPECT_EQ(det.models()[0].validation_frames, 22);
  EXPECT_GT(det.models()[0].validation_recall, 0.7);
}

TEST_F(DetectorTest, ModelFilesRoundTripAndRejectTampering) {
  SyntheticScene s;
  s.frames = 12;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "rec", s, true, 2);
  DetectorOptions o = Options();
  o.mining.hard_rounds = 1;
  const LandmarkDetector det = TrainDetector(rec, testing::SyntheticLabels(s, 3), {}, o);
  det.Save(root_ / "det");
  const LandmarkDetector back = LandmarkDetector::Load(root_ / "det");
  const cv::Mat image = rec.LoadImage(5);
  const auto a = det.DetectBest(image), b = back.DetectBest(image);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].score, b[0].score);
  EXPECT_EQ(a[0].box.x, b[0].box.x);
  EXPECT_EQ(back.model(3).threshold, det.model(3).threshold);
  EXPECT_EQ(back.model(3).context, det.model(3).context);
  EXPECT_EQ(back.model(3).context_width, det.model(3).context_width);
  EXPECT_EQ(back.model(3).far_recall, det.model(3).far_recall);
  EXPECT_EQ(back.model(3).far_score, det.model(3).far_score);
  // Every stored option comes back, nested ones too.
  EXPECT_EQ(detector::OptionsJson(back.options()), detector::OptionsJson(o));
  EXPECT_EQ(back.options().pyramid.max_search_stretch, o.pyramid.max_search_stretch);
  EXPECT_EQ(back.options().svm.random_seed, o.svm.random_seed);
  EXPECT_EQ(back.options().anchor_boards.bottom, o.anchor_boards.bottom);
  // A field missing from model.json is an error naming it, not a default filled in; so is a
  // model of an older format.
  const std::string manifest = ReadFile(root_ / "det" / "model.json");
  const auto load_error = [&](const std::function<void(nlohmann::json*)>& edit) {
    nlohmann::json j = nlohmann::json::parse(manifest);
    edit(&j);
    SealManifest(&j);
    WriteFileAtomic(root_ / "det" / "model.json", j.dump());
    try {
      LandmarkDetector::Load(root_ / "det");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  const auto expect_error = [&](const std::function<void(nlohmann::json*)>& edit, const std::string& needle) {
    const std::string e = load_error(edit);
    EXPECT_NE(e.find(needle), std::string::npos) << "wanted '" << needle << "' in: " << e;
  };
  expect_error([](nlohmann::json* j) { (*j)["options"]["pyramid"].erase("max_search_stretch"); },
               "pyramid: field 'max_search_stretch': missing");
  expect_error([](nlohmann::json* j) { (*j)["options"].erase("mining"); }, "field 'mining': missing");
  expect_error([](nlohmann::json* j) { (*j)["options"]["calibration"]["frames"] = -1; }, "calibration.frames");
  expect_error([](nlohmann::json* j) { (*j)["options"]["svm"].erase("random_seed"); },
               "svm: field 'random_seed': missing");
  expect_error([](nlohmann::json* j) { (*j)["options"]["anchor_boards"]["hide"] = 1; },
               "anchor_boards: field 'hide': wrong type");
  expect_error([](nlohmann::json* j) { (*j)["options"]["pyramid"]["cell"] = 4.5; }, "cell");
  expect_error([](nlohmann::json* j) { (*j)["landmarks"][0].erase("context_width"); },
               "field 'context_width': missing");
  expect_error([](nlohmann::json* j) { (*j)["format_version"] = kDetectorFormatVersion - 1; }, "train it again");
  EXPECT_EQ(load_error([](nlohmann::json*) {}), "loaded");
  // Flip one byte of the weights: the checksum catches it.
  std::string bytes = ReadFile(root_ / "det" / "weights.bin");
  bytes[bytes.size() - 3] ^= 0x40;
  WriteFileAtomic(root_ / "det" / "weights.bin", bytes);
  EXPECT_THROW(LandmarkDetector::Load(root_ / "det"), Error);
  EXPECT_THROW(LandmarkDetector::Load(root_ / "nothing"), Error);
}

TEST_F(DetectorTest, RejectsEmptyAndForeignLabels) {
  SyntheticScene s;
  s.frames = 6;
  const Recording rec = testing::MakeSyntheticRecording(root_ / "rec", s, true, 2);
  EXPECT_THROW(TrainDetector(rec, {}, {}, Options()), Error);
  std::vector<LabelRow> labels = testing::SyntheticLabels(s);
  labels.push_back({500, 0, {1, 1, 20, 20}, AnchorSource::kDetector});
  try {
    TrainDetector(rec, labels, {}, Options());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 500"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slowmark
