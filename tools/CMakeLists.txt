# The garden simulator library (tools/simgarden) and the slowmark CLI.
add_subdirectory(simgarden)

# The whole pipeline on a simulated garden (`slowmark demo`, the integration test).
add_library(slowmark_demo STATIC demo_pipeline.cpp)
target_include_directories(slowmark_demo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(slowmark_demo PUBLIC slowmark::localize slowmark::landmarks slowmark::anchors slowmark::simgarden)

add_executable(slowmark
  slowmark_main.cpp
  cli_anchors.cpp
  cli_common.cpp
  cli_demo.cpp
  cli_export.cpp
  cli_import.cpp
  cli_inspect.cpp
  cli_landmarks.cpp
  cli_landmarks_check.cpp
  cli_landmarks_define.cpp
  cli_landmarks_detect.cpp
  cli_landmarks_label.cpp
  cli_landmarks_train.cpp
  cli_poses.cpp
  cli_localize.cpp
  cli_map.cpp
  cli_evaluate.cpp
  cli_report.cpp
  cli_reproject.cpp
  cli_sfa.cpp
  cli_simulate.cpp
  cli_zones.cpp
  landmark_pick.cpp
)
target_link_libraries(slowmark PRIVATE slowmark_demo slowmark::core slowmark::anchors slowmark::landmarks slowmark::localize slowmark::sfa slowmark::simgarden slowmark::poses slowmark::zones CLI11::CLI11 opencv_highgui)
target_compile_definitions(slowmark PRIVATE SLOWMARK_VERSION="${PROJECT_VERSION}")
