#include "core/image_file.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/core/test_dir.h"

namespace slowmark {
namespace {

using testing::TempDirTest;
using testing::WriteText;

// A textured 8-bit colour image, so that the JPEG has real entropy-coded data.
cv::Mat Texture(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, 0, 255);
  return image;
}

std::string Encode(const std::string& ext, const cv::Mat& image, const std::vector<int>& params = {}) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes, params));
  return std::string(bytes.begin(), bytes.end());
}

class ImageFileTest : public TempDirTest {};

TEST_F(ImageFileTest, CompleteImagesPass) {
  const cv::Size size(96, 32);
  for (const auto& [name, bytes] :
       std::vector<std::pair<std::string, std::string>>{
           {"a.jpg", Encode(".jpg", Texture(96, 32))},
           {"p.jpg", Encode(".jpg", Texture(96, 32), {cv::IMWRITE_JPEG_PROGRESSIVE, 1})},
           {"r.jpg", Encode(".jpg", Texture(96, 32), {cv::IMWRITE_JPEG_RST_INTERVAL, 2})},
           {"g.png", Encode(".png", cv::Mat(32, 96, CV_8UC1, cv::Scalar(7)))},
           {"t.jpg", Encode(".jpg", Texture(96, 32)) + "a phone's trailer after the end marker"}}) {
    WriteText(root_ / name, bytes);
    EXPECT_EQ(ImageFileProblem(root_ / name, size), "") << name;
    EXPECT_EQ(ImageFileSize(root_ / name), size) << name;
  }
  EXPECT_TRUE(JpegIsComplete(Encode(".jpg", Texture(96, 32), {cv::IMWRITE_JPEG_PROGRESSIVE, 1})));
}

TEST_F(ImageFileTest, TruncatedJpegIsRefused) {
  for (const bool progressive : {false, true}) {
    const std::string full = Encode(".jpg", Texture(96, 32), {cv::IMWRITE_JPEG_PROGRESSIVE, progressive});
    ASSERT_TRUE(JpegIsComplete(full));
    // Cut in the middle of the data, just before the end marker, and in the headers.
    for (const size_t keep : {full.size() / 2, full.size() - 2, full.size() - 1, size_t(100), size_t(3)}) {
      const std::string cut = full.substr(0, keep);
      EXPECT_FALSE(JpegIsComplete(cut)) << keep << " of " << full.size();
      WriteText(root_ / "cut.jpg", cut);
      EXPECT_NE(ImageFileProblem(root_ / "cut.jpg", cv::Size(96, 32)).find("truncated JPEG"), std::string::npos)
          << keep;
    }
  }
}

TEST_F(ImageFileTest, SixteenBitPngIsRefused) {
  WriteText(root_ / "deep.png", Encode(".png", cv::Mat(32, 96, CV_16UC3, cv::Scalar(1000, 2000, 3000))));
  const std::string problem = ImageFileProblem(root_ / "deep.png", cv::Size(96, 32));
  EXPECT_NE(problem.find("16-bit"), std::string::npos) << problem;
}

TEST_F(ImageFileTest, OtherProblemsAreNamed) {
  EXPECT_EQ(ImageFileProblem(root_ / "none.jpg", cv::Size(96, 32)), "image missing");
  WriteText(root_ / "text.png", "not an image");
  EXPECT_NE(ImageFileProblem(root_ / "text.png", cv::Size(96, 32)).find("cannot be decoded"), std::string::npos);
  WriteText(root_ / "a.png", Encode(".png", Texture(64, 32)));
  EXPECT_EQ(ImageFileProblem(root_ / "a.png", cv::Size(96, 32)), "image is 64x32 but recording.json's camera is 96x32");
  EXPECT_FALSE(JpegIsComplete(""));
  EXPECT_FALSE(JpegIsComplete("\xFF\xD8\xFF"));
}

}  // namespace
}  // namespace slowmark
