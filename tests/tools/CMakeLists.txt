# End-to-end tests of the slowmark CLI verbs (inspect, reproject, simulate, preview):
# they run the built binary from SLOWMARK_BIN.
slowmark_add_test(slowmark_cli_tests
  SOURCES
    cli_inspect_test.cpp
    cli_reproject_test.cpp
    cli_simulate_test.cpp
  DEPS
    slowmark::core
)
add_dependencies(slowmark_cli_tests slowmark)
