# Fuzz targets of the readers of user files (issue 24 §5; README.md here).
#   fuzz_replay_<target>: the target with a small main that replays files (any compiler, part of
#                         the test suite: ctest -R Fuzz);
#   fuzz_<target>:        the libFuzzer executable, with SLOWMARK_FUZZ=ON and clang
#                         (bench/fuzz.sh builds and runs them).
# Each target with the one layer library it needs (and that library's own dependencies).
set(SLOWMARK_FUZZ_TARGETS
  recording:core
  sfa_csv:core
  typed_arrays:core
  landmarks_json:landmarks
  colmap_text:poses
  colmap_binary:poses
  import:poses
  tables:localize
  model:localize
)

set(fuzz_executables)
foreach(entry ${SLOWMARK_FUZZ_TARGETS})
  string(REPLACE ":" ";" entry ${entry})
  list(GET entry 0 target)
  list(GET entry 1 layer)
  add_executable(fuzz_replay_${target} fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE slowmark::${layer})
  if(SLOWMARK_BUILD_TESTS)
    add_test(NAME Fuzz.${target}
             COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
    set_tests_properties(Fuzz.${target} PROPERTIES TIMEOUT 60)
  endif()
  if(SLOWMARK_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE slowmark::${layer})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    list(APPEND fuzz_executables fuzz_${target})
  endif()
endforeach()

if(SLOWMARK_FUZZ)
  add_custom_target(fuzz_all DEPENDS ${fuzz_executables})
endif()
