# End-to-end tests of the slowmark CLI verbs (inspect, reproject, simulate, preview, evaluate):
# they run the built binary from SLOWMARK_BIN.
slowmark_add_test(slowmark_cli_tests
  SOURCES
    cli_evaluate_test.cpp
    cli_outputs_test.cpp
    cli_import_test.cpp
    cli_inspect_test.cpp
    cli_kill_test.cpp
    cli_poses_test.cpp
    cli_reproject_test.cpp
    cli_simulate_test.cpp
    cli_zones_test.cpp
  DEPS
    slowmark::core
)
target_link_libraries(slowmark_cli_tests PRIVATE ${OpenCV_LIBS})
add_dependencies(slowmark_cli_tests slowmark)

# The reduced pipeline end to end (issue 5): RunDemo on a 720 x 120 small garden.
slowmark_add_test(slowmark_demo_tests
  SOURCES
    demo_pipeline_test.cpp
  DEPS
    slowmark_demo
  LABELS pipeline
)

# The bad-input matrix of issue 24: every hostile input as a row (command, exit code, message,
# no output written), through the built binary.
slowmark_add_test(slowmark_bad_input_tests
  SOURCES
    bad_input_test.cpp
  DEPS
    slowmark::sfa
)
add_dependencies(slowmark_bad_input_tests slowmark)

# Every verb's outputs read back by the library's readers (issue 24 §4), through the built binary.
slowmark_add_test(slowmark_roundtrip_tests
  SOURCES
    cli_roundtrip_test.cpp
  DEPS
    slowmark::localize
    slowmark::poses
    slowmark::zones
)
add_dependencies(slowmark_roundtrip_tests slowmark)
