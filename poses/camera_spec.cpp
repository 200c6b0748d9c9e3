#include "poses/camera_spec.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/geometry.h"
#include "poses/colmap_model.h"
#include "poses/colmap_projection.h"
#include "poses/text_lines.h"

namespace fs = std::filesystem;

namespace slowmark {
namespace {

using text::Lower;
using text::ToNumber;
using text::Trim;

constexpr double kDeg = kPi / 180.0;


// The comma-separated numbers of a spec; their count must be one of `counts`.
std::vector<double> SpecNumbers(const std::string& spec, const std::string& values,
                                const std::vector<std::string>& names,
                                const std::vector<size_t>& counts) {
  std::vector<std::string> parts;
  std::stringstream in(values);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  if (!values.empty() && values.back() == ',') parts.push_back("");
  std::string expected;
  size_t open = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    if (std::find(counts.begin(), counts.end(), i) != counts.end() && i > 0) {
      expected += "[";
      ++open;
    }
    expected += (i ? "," : "") + names[i];
  }
  expected += std::string(open, ']');
  if (std::find(counts.begin(), counts.end(), parts.size()) == counts.end())
    throw UsageError("--camera '" + spec + "': expected " + expected + " (got " +
                     std::to_string(parts.size()) + " numbers)");
  std::vector<double> out;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::optional<double> v = ToNumber(parts[i]);
    if (!v || !std::isfinite(*v))
      throw UsageError("--camera '" + spec + "': field '" + names[i] + "': not a finite number ('" +
                       parts[i] + "')");
    out.push_back(*v);
  }
  return out;
}

// A pinhole with OpenCV's distortion {k1, k2, p1, p2, k3} (all zero: the ideal pinhole).
CameraModel PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                          const std::array<double, 5>& k1_k2_p1_p2_k3) {
  return CameraModel::PinholeWithDistortion(width, height, fx, fy, cx, cy, k1_k2_p1_p2_k3);
}

// COLMAP's cameras.txt with one camera; its principal point moved to integer pixel centres.
CameraModel ReadColmapCalibration(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  std::map<uint32_t, ColmapCamera> cameras;
  try {
    cameras = ReadCamerasText(path);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) +
                " (a .txt calibration is read as COLMAP's cameras.txt: CAMERA_ID MODEL WIDTH "
                "HEIGHT PARAMS; for other files give --camera)");
  }
  if (cameras.size() != 1)
    ThrowAt(file, 0, "CAMERA_ID",
            std::to_string(cameras.size()) +
                " cameras: an import takes one camera (keep its line only)");
  const ColmapCamera& cam = cameras.begin()->second;
  if (cam.width != width || cam.height != height)
    ThrowAt(file, 0, "WIDTH",
            "the camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                " but the images are " + std::to_string(width) + "x" + std::to_string(height));
  const std::vector<double>& p = cam.params;
  const auto need = [&](size_t n) {
    if (p.size() != n)
      ThrowAt(file, 0, "PARAMS",
              cam.model + " has " + std::to_string(n) + " parameters, got " +
                  std::to_string(p.size()));
  };
  const Eigen::Vector2d shift = SlowmarkPixelFromColmap(Eigen::Vector2d::Zero());
  const auto pinhole = [&](double fx, double fy, double cx, double cy,
                           const std::array<double, 5>& d) {
    return PinholeCamera(width, height, fx, fy, cx + shift.x(), cy + shift.y(), d);
  };
  CameraModel c;
  try {
    if (cam.model == "SIMPLE_PINHOLE") {
      need(3);
      c = pinhole(p[0], p[0], p[1], p[2], {0, 0, 0, 0, 0});
    } else if (cam.model == "PINHOLE") {
      need(4);
      c = pinhole(p[0], p[1], p[2], p[3], {0, 0, 0, 0, 0});
    } else if (cam.model == "SIMPLE_RADIAL") {
      need(4);
      c = pinhole(p[0], p[0], p[1], p[2], {p[3], 0, 0, 0, 0});
    } else if (cam.model == "RADIAL") {
      need(5);
      c = pinhole(p[0], p[0], p[1], p[2], {p[3], p[4], 0, 0, 0});
    } else if (cam.model == "OPENCV") {
      need(8);
      c = pinhole(p[0], p[1], p[2], p[3], {p[4], p[5], p[6], p[7], 0});
    } else if (cam.model == "FULL_OPENCV") {
      need(12);
      if (p[9] != 0 || p[10] != 0 || p[11] != 0)
        ThrowAt(file, 0, "PARAMS",
                "FULL_OPENCV's rational coefficients k4, k5, k6 must be 0 (not supported)");
      c = pinhole(p[0], p[1], p[2], p[3], {p[4], p[5], p[6], p[7], p[8]});
    } else if (cam.model == "OPENCV_FISHEYE") {
      need(8);
      c = CameraModel::Fisheye(width, height, p[0], p[1], p[2] + shift.x(), p[3] + shift.y(),
                               {p[4], p[5], p[6], p[7]});
    } else {
      ThrowAt(file, 0, "MODEL",
              "COLMAP model " + cam.model +
                  " is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, "
                  "FULL_OPENCV, OPENCV_FISHEYE are)");
    }
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "PARAMS", e.what());
  }
  return c;
}

cv::Mat ReadMatrix(const cv::FileStorage& fs, const char* key, const std::string& file) {
  const cv::FileNode node = fs[key];
  if (node.empty()) ThrowAt(file, 0, key, "missing (an OpenCV calibration file has it)");
  // OpenCV allocates the stated rows x cols before reading the data (cols: 2^31 asked 17 GB):
  // bound them first. A camera matrix has 9 values, distortion coefficients at most 14.
  const bool sized = node.isMap() && node["rows"].isInt() && node["cols"].isInt() && int(node["rows"]) >= 1 &&
                     int(node["cols"]) >= 1 && int(node["rows"]) <= 16 && int(node["cols"]) <= 16;
  if (!sized) ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix) of at most 16 x 16 values");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix)");
  }
  if (m.empty()) ThrowAt(file, 0, key, "must be an OpenCV matrix (!!opencv-matrix)");
  m.convertTo(m, CV_64F);
  for (int i = 0; i < int(m.total()); ++i)
    if (!std::isfinite(m.at<double>(i))) ThrowAt(file, 0, key, "must be finite");
  return m;
}

void CheckStatedSize(const cv::FileStorage& fs, const char* key, int actual,
                     const std::string& file) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return;
  if (!node.isInt() && !node.isReal()) ThrowAt(file, 0, key, "must be a number of pixels");
  const double stated = double(node);  // compared as a double: int(4.7e38) is undefined
  if (stated != double(actual))
    ThrowAt(file, 0, key,
            FormatNumber(stated) + " px, but the images are " + std::to_string(actual) +
                " px (calibrated at another resolution?)");
}

CameraModel ReadOpenCvCalibration(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  cv::FileStorage fs;
  try {
    fs.open(file, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    ThrowAt(file, 0, "", "not an OpenCV calibration file (YAML/XML): " + std::string(e.err));
  } catch (const std::exception& e) {  // OpenCV's parser lets std::length_error out on some malformed text
    ThrowAt(file, 0, "", "not an OpenCV calibration file (YAML/XML): " + std::string(e.what()));
  }
  if (!fs.isOpened()) ThrowAt(file, 0, "", "cannot be opened as an OpenCV FileStorage file");
  // fs[key] asserts (cv::Exception) unless the top level is a map.
  if (!fs.root().isMap()) ThrowAt(file, 0, "", "not an OpenCV calibration file: the top level is not a map of keys");
  CheckStatedSize(fs, "image_width", width, file);
  CheckStatedSize(fs, "image_height", height, file);
  const cv::Mat k = ReadMatrix(fs, "camera_matrix", file);
  if (k.rows != 3 || k.cols != 3) ThrowAt(file, 0, "camera_matrix", "must be 3x3");
  const cv::Mat d = ReadMatrix(fs, "distortion_coefficients", file);
  const cv::FileNode fisheye_node = fs["fisheye_model"];
  const bool fisheye = !fisheye_node.empty() && int(fisheye_node) != 0;
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1);
  const double cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
  if (k.at<double>(0, 1) != 0)
    ThrowAt(file, 0, "camera_matrix", "non-zero skew is not supported");
  std::vector<double> coeffs(d.begin<double>(), d.end<double>());
  CameraModel c;
  if (fisheye) {
    if (coeffs.size() != 4)
      ThrowAt(file, 0, "distortion_coefficients",
              "a fisheye calibration has 4 coefficients (k1..k4), got " +
                  std::to_string(coeffs.size()));
    c = CameraModel::Fisheye(width, height, fx, fy, cx, cy,
                             {coeffs[0], coeffs[1], coeffs[2], coeffs[3]});
  } else {
    if (coeffs.size() < 4)
      ThrowAt(file, 0, "distortion_coefficients",
              "expected 4, 5, 8, 12 or 14 coefficients (k1, k2, p1, p2[, k3, ...]), got " +
                  std::to_string(coeffs.size()));
    for (size_t i = 5; i < coeffs.size(); ++i)
      if (coeffs[i] != 0)
        ThrowAt(file, 0, "distortion_coefficients",
                "coefficient " + std::to_string(i + 1) +
                    " (k4 and beyond: rational, thin prism, tilt) is non-zero: only k1, k2, p1, "
                    "p2, k3 are supported");
    const std::array<double, 5> d{
        {coeffs[0], coeffs[1], coeffs[2], coeffs[3], coeffs.size() > 4 ? coeffs[4] : 0.0}};
    try {
      c = PinholeCamera(width, height, fx, fy, cx, cy, d);
    } catch (const UsageError& e) {
      ThrowAt(file, 0, "camera_matrix", e.what());
    }
  }
  try {
    c.Check();
  } catch (const UsageError& e) {
    ThrowAt(file, 0, "camera_matrix", e.what());
  }
  return c;
}

}  // namespace

CameraModel ParseCameraSpec(const std::string& spec, int width, int height) {
  const size_t colon = spec.find(':');
  const std::string kind = Lower(Trim(spec.substr(0, colon)));
  const std::string values = colon == std::string::npos ? "" : spec.substr(colon + 1);
  CameraModel c;
  if (kind == "pinhole") {
    const std::vector<double> v = SpecNumbers(
        spec, values, {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"}, {4, 8, 9});
    std::array<double, 5> d{{0, 0, 0, 0, 0}};
    for (size_t i = 4; i < v.size(); ++i) d[i - 4] = v[i];
    try {
      c = PinholeCamera(width, height, v[0], v[1], v[2], v[3], d);
    } catch (const UsageError& e) {
      throw UsageError("--camera '" + spec + "': " + e.what());
    }
  } else if (kind == "fisheye") {
    const std::vector<double> v =
        SpecNumbers(spec, values, {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"}, {8});
    c = CameraModel::Fisheye(width, height, v[0], v[1], v[2], v[3], {v[4], v[5], v[6], v[7]});
  } else if (kind == "panorama") {
    const std::vector<double> v =
        SpecNumbers(spec, values, {"VFOV_DEG", "ELEVATION_DEG"}, {1, 2});
    if (!(v[0] > 0 && v[0] <= 180))
      throw UsageError("--camera '" + spec + "': field 'VFOV_DEG': must be in (0, 180] degrees");
    c = CameraModel::Panorama(width, height, v[0] * kDeg, v.size() > 1 ? v[1] * kDeg : 0.0);
  } else {
    throw UsageError("--camera '" + spec +
                     "': unknown model (expected pinhole:fx,fy,cx,cy[,k1,k2,p1,p2], "
                     "fisheye:fx,fy,cx,cy,k1,k2,k3,k4 or panorama:VFOV_DEG)");
  }
  try {
    c.Check();
  } catch (const UsageError& e) {
    throw UsageError("--camera '" + spec + "': " + e.what());
  }
  return c;
}

CameraModel ReadCalibrationFile(const fs::path& file, int width, int height) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) ThrowAt(file.string(), 0, "", "missing or not a file");
  if (Lower(file.extension().string()) == ".txt")
    return ReadColmapCalibration(file, width, height);
  return ReadOpenCvCalibration(file, width, height);
}

}  // namespace slowmark
