// Fuzz target: the readers of `slowmark import` and `poses` (poses/tum.h, poses/recording_import.h).
//   first byte % 8 = 0: ReadTum, the rest is a TUM file; what was read is written (TumText) and
//                       read back: the writer promises an exact round trip;
//                    1: ReadPoseFile (CSV t,x,y,yaw or TUM), body poses;
//                    2: ReadPoseFile, camera poses (through a pitched mounting);
//                    3: ReadTimestamps;
//                    4: ReadCalibrationFile, an OpenCV YAML file, for 640 x 480 images;
//                    5: ReadCalibrationFile, an OpenCV XML file;
//                    6: ReadCalibrationFile, a COLMAP cameras.txt;
//                    7: ParseCameraSpec (the --camera string), for 640 x 480 images.
#include <cmath>
#include <cstdint>

#include "core/error.h"
#include "poses/recording_import.h"
#include "poses/tum.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slowmark;
  if (size == 0) return 0;
  const std::string rest = fuzz::Rest(data, size);
  const Eigen::Matrix3d pitched =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() * CameraFromRobotForward().transpose();
  try {
    switch (data[0] % 8) {
      case 0: {
        const auto poses = ReadTum(fuzz::WriteScratch("poses.tum", rest));
        try {
          const auto again = ReadTum(fuzz::WriteScratch("poses_again.tum", TumText(poses)));
          if (again.size() != poses.size()) fuzz::Finding("TUM round trip: count differs");
        } catch (const Error& e) {
          fuzz::Finding(std::string("TUM round trip refused: ") + e.what());
        }
        break;
      }
      case 1: (void)ReadPoseFile(fuzz::WriteScratch("odometry.csv", rest), TrajectoryFrame::kBody, pitched); break;
      case 2: (void)ReadPoseFile(fuzz::WriteScratch("odometry.csv", rest), TrajectoryFrame::kCamera, pitched); break;
      case 3: (void)ReadTimestamps(fuzz::WriteScratch("times.txt", rest)); break;
      case 4: (void)ReadCalibrationFile(fuzz::WriteScratch("calibration.yaml", rest), 640, 480); break;
      case 5: (void)ReadCalibrationFile(fuzz::WriteScratch("calibration.xml", rest), 640, 480); break;
      case 6: (void)ReadCalibrationFile(fuzz::WriteScratch("cameras.txt", rest), 640, 480); break;
      default: (void)ParseCameraSpec(rest, 640, 480); break;
    }
  } catch (const Error&) {
  }
  return 0;
}
