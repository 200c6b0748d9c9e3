slowmark_add_test(slowmark_core_tests
  SOURCES
    recording_test.cpp
    reproject_test.cpp
  DEPS
    slowmark::core
)
