# slowmark_add_library(<layer> SOURCES ... DEPS ...)
#   Adds the layer library slowmark_<layer> with alias slowmark::<layer>.
#   The repository root is the include root: #include "core/error.h".
function(slowmark_add_library layer)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(slowmark_${layer} STATIC ${ARG_SOURCES})
  add_library(slowmark::${layer} ALIAS slowmark_${layer})
  target_include_directories(slowmark_${layer} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(slowmark_${layer} PUBLIC ${ARG_DEPS})
endfunction()

# slowmark_add_test(<name> SOURCES ... DEPS ... [LABELS ...])
#   One GoogleTest executable per layer; each TEST becomes one CTest test. LABELS label every
#   test of the executable: `pipeline` marks the slow end-to-end runs, which CI's sanitizer job
#   leaves out (ctest -LE pipeline); every unit test runs there.
function(slowmark_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SLOWMARK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SLOWMARK_BIN=${CMAKE_BINARY_DIR}/bin" LABELS "${ARG_LABELS}")
endfunction()
