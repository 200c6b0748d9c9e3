# The landmarks layer (docs/design.md §5): landmark specs (landmarks.json) and the ways to define
# them, labels from anchors (labels.csv, YOLO / COCO export), the HOG + linear SVM landmark
# detector with hard negative mining, and 120x120 landmark views. Depends on anchors and core.
slowmark_add_library(landmarks
  SOURCES
    anchor_boards.cpp
    box_refinement.cpp
    define.cpp
    detection_sheet.cpp
    detections.cpp
    detector.cpp
    detector_io.cpp
    detector_options.cpp
    detector_training.cpp
    feature_pyramid.cpp
    hog.cpp
    labels.cpp
    landmark_check.cpp
    landmark_region.cpp
    landmark_spec.cpp
    linear_svm.cpp
    model_trainer.cpp
    odometry_fill.cpp
    row_prior.cpp
    views.cpp
    wall_model.cpp
    window_scores.cpp
    window_search.cpp
  DEPS
    slowmark::anchors
    slowmark::core
)
# OpenCV's image processing modules are used only inside the .cpp files (cv::Mat, Eigen and
# nlohmann-json in the headers come with slowmark::core).
target_link_libraries(slowmark_landmarks PRIVATE ${OpenCV_LIBS})
