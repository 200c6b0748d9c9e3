slowmark_add_test(slowmark_simgarden_tests
  SOURCES
    scene_test.cpp
    tag_fidelity_test.cpp
  DEPS
    slowmark::simgarden
    slowmark::anchors
)
