// A small valid recording for tests, and helpers to break it on purpose.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/recording.h"
#include "core/truth.h"
#include "tests/core/test_dir.h"

namespace slowmark::testing {

struct SampleRecordingOptions {
  int frames = 5;              // number of frames
  int width = 64;              // panorama width, pixels
  int height = 16;             // panorama height, pixels
  bool truth = true;           // truth pose in every frame
  bool odometry = true;        // odom_* columns
  bool zones = true;           // zone column
  bool truth_file = true;      // truth.csv with one tag box per frame
  std::string extension = ".png";
};

// Frame i shows a gradient whose brightness depends on i, so images differ.
inline cv::Mat SampleImage(int i, int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar((x * 4 + i * 10) % 256), uchar(y * 8 % 256),
                                            uchar((x + y + i) % 256));
  return image;
}

inline std::vector<FrameRecord> SampleFrames(const SampleRecordingOptions& o) {
  std::vector<FrameRecord> frames;
  for (int i = 0; i < o.frames; ++i) {
    FrameRecord f;
    f.frame = 10 + i;
    f.t = 0.2 * i;
    if (o.truth) f.truth = Pose2{1.0 + 0.5 * i, 2.0 - 0.25 * i, 0.1 * i};
    if (o.odometry) f.odom = Pose2{1.0 + 0.51 * i, 2.0 - 0.24 * i, 0.11 * i};
    if (o.zones) f.zone = i < 3 ? "front lawn" : "patio";
    frames.push_back(f);
  }
  return frames;
}

// Writes a recording into `dir` and returns the frames written.
inline std::vector<FrameRecord> WriteSampleRecording(const std::filesystem::path& dir,
                                                     const SampleRecordingOptions& o = {}) {
  RecordingInfo info;
  info.camera = CameraModel::Panorama(o.width, o.height, 1.0);
  info.source = {{"tool", "tests"}, {"seed", 7}};
  RecordingWriterOptions wo;
  wo.image_extension = o.extension;
  RecordingWriter writer(dir, info, wo);
  std::vector<FrameRecord> frames = SampleFrames(o);
  std::vector<TruthRow> truth;
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i].image = writer.WriteImage(frames[i].frame, SampleImage(int(i), o.width, o.height));
    truth.push_back({frames[i].frame, "tag", 3, Box{o.width - 4.0, 2.0, 8.0, 5.5}, i % 2 == 0});
  }
  if (o.truth_file) writer.WriteFile("truth.csv", TruthCsv(truth));
  writer.Commit(frames, o.odometry, o.zones);
  return frames;
}

// Replaces 1-based line `line` of a text file.
inline void ReplaceLine(const std::filesystem::path& file, int line, const std::string& text) {
  std::istringstream in(ReadText(file));
  std::string out, cur;
  for (int n = 1; std::getline(in, cur); ++n) out += (n == line ? text : cur) + "\n";
  WriteText(file, out);
}

inline std::string Line(const std::filesystem::path& file, int line) {
  std::istringstream in(ReadText(file));
  std::string cur;
  for (int n = 1; std::getline(in, cur); ++n)
    if (n == line) return cur;
  return "";
}


// Runs `read` and expects an Error whose message contains "<file>:<line>: field '<field>'"
// and `detail`.
template <typename F>
void ExpectErrorAt(F read, const std::string& file, long line, const std::string& field,
                   const std::string& detail) {
  try {
    read();
    ADD_FAILURE() << "expected an Error at " << file << ":" << line << " field " << field;
  } catch (const Error& e) {
    const std::string msg = e.what();
    const std::string where = file + ":" + std::to_string(line) + ": field '" + field + "'";
    EXPECT_NE(msg.find(where), std::string::npos) << "message: " << msg << "\nwanted: " << where;
    EXPECT_NE(msg.find(detail), std::string::npos) << "message: " << msg << "\nwanted: " << detail;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

}  // namespace slowmark::testing
