slowmark_add_test(slowmark_localize_tests
  SOURCES
    estimates_test.cpp
    estimator_test.cpp
    fusion_test.cpp
    scaling_test.cpp
    sequences_test.cpp
    support_test.cpp
    temporal_filter_test.cpp
    evaluation_test.cpp
    landmark_pipeline_test.cpp
    landmark_geometry_test.cpp
    landmark_sfa_test.cpp
    localization_model_test.cpp
    quick_validation_test.cpp
    zone_matrix_plot_test.cpp
  DEPS
    slowmark::localize
    slowmark::simgarden
)

# The Fourier-SFA method trained and run end to end on a simulated garden: a pipeline test.
slowmark_add_test(slowmark_localize_pipeline_tests
  SOURCES
    fourier_pipeline_test.cpp
  DEPS
    slowmark::localize
    slowmark::simgarden
  LABELS pipeline
)
