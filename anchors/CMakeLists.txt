slowmark_add_library(anchors
  SOURCES
    apriltag_detector.cpp
  DEPS
    slowmark::core
    apriltag::apriltag
    ${OpenCV_LIBS}
)
