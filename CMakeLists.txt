cmake_minimum_required(VERSION 3.18)
project(slowmark VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLOWMARK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLOWMARK_BUILD_BENCH "Build the Google Benchmark executables in bench/" OFF)
option(SLOWMARK_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(SLOWMARK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see bench/fuzz.sh)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)
if(SLOWMARK_SANITIZE)
  # ASan + UBSan for CI's sanitizer job (.ci/run). -O2 -g1 comes after the build type's flags
  # and wins: it compiles faster than -O3 and keeps line numbers in the reports. Not -O1: at -O1
  # the HOG, SVM and Eigen loops are neither inlined nor vectorized and the detector's tests ran
  # 12-15 times slower than in Release. Any UBSan finding aborts, so that a test fails instead
  # of printing a warning nobody reads.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O2 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SLOWMARK_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video tracking highgui features2d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(apriltag REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

include(cmake/slowmark_helpers.cmake)

# Layers, in dependency order (docs/design.md §3): core <- anchors <- landmarks; core <- sfa;
# landmarks, sfa <- localize; anchors <- poses; everything <- tools.
add_subdirectory(core)
add_subdirectory(sfa)
add_subdirectory(anchors)
add_subdirectory(landmarks)
add_subdirectory(localize)
add_subdirectory(localize/binary)
add_subdirectory(localize/zones)
add_subdirectory(poses)
add_subdirectory(tools)

if(SLOWMARK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(SLOWMARK_FUZZ AND NOT SLOWMARK_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
if(SLOWMARK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
