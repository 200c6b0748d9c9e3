# Tests of the landmarks layer: specs, define modes, labels and exports, HOG, SVM, binary
# arrays, the detector, views, and `slowmark landmarks` end to end (synthetic recordings).
slowmark_add_test(slowmark_landmarks_tests
  SOURCES
    anchor_boards_test.cpp
    box_refinement_test.cpp
    cli_landmarks_test.cpp
    define_test.cpp
    detections_test.cpp
    detection_sheet_test.cpp
    detector_options_test.cpp
    detector_test.cpp
    feature_pyramid_test.cpp
    hog_test.cpp
    labels_test.cpp
    landmark_check_test.cpp
    landmark_spec_test.cpp
    linear_svm_test.cpp
    odometry_fill_test.cpp
    row_prior_test.cpp
    views_test.cpp
    wall_model_test.cpp
    window_scores_test.cpp
  DEPS
    slowmark::landmarks
)
add_dependencies(slowmark_landmarks_tests slowmark)
