# The anchors layer (docs/design.md §5): the AnchorDetector interface, the AprilTag detector,
# tracks over a recording with tracker gap filling, anchors.csv. Depends on core.
slowmark_add_library(anchors
  SOURCES
    anchor_track.cpp
    anchors_csv.cpp
    apriltag_detector.cpp
  DEPS
    slowmark::core
)
# libapriltag and OpenCV's tracking modules are used only inside the .cpp files.
target_link_libraries(slowmark_anchors PRIVATE apriltag::apriltag ${OpenCV_LIBS})
