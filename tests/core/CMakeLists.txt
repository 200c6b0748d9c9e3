slowmark_add_test(slowmark_core_tests
  SOURCES
    camera_test.cpp
    recording_test.cpp
    reproject_test.cpp
  DEPS
    slowmark::core
)
