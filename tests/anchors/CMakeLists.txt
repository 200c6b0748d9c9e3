# Tests of the anchors layer: the AprilTag detector on synthetic tags, anchors.csv, tracker
# gap filling, `slowmark anchors`.
slowmark_add_test(slowmark_anchors_tests
  SOURCES
    anchors_csv_test.cpp
    apriltag_detector_test.cpp
    anchor_track_test.cpp
    cli_anchors_test.cpp
  DEPS
    slowmark::anchors
    slowmark::simgarden
)
add_dependencies(slowmark_anchors_tests slowmark)
