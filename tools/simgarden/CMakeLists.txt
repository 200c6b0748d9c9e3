# The garden simulator: scenes, a CPU ray caster, trajectories and odometry.
add_library(slowmark_simgarden STATIC
  builder.cpp
  preview.cpp
  raycast.cpp
  renderer.cpp
  scene.cpp
  scenes.cpp
  shading.cpp
  simulate.cpp
  trajectory.cpp
)
add_library(slowmark::simgarden ALIAS slowmark_simgarden)
target_include_directories(slowmark_simgarden PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(slowmark_simgarden PUBLIC slowmark::core apriltag::apriltag apriltag::apriltag-utils)
