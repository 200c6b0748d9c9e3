slowmark_add_library(localize
  SOURCES
    estimates.cpp
    estimator.cpp
    evaluation.cpp
    filtered_estimates.cpp
    fourier_sfa.cpp
    fusion.cpp
    landmark_geometry.cpp
    landmark_sfa.cpp
    localization_model.cpp
    localizer.cpp
    motion_model.cpp
    pipeline.cpp
    plot.cpp
    position_measurement.cpp
    quick_validation.cpp
    report.cpp
    scaling.cpp
    sequences.cpp
    support.cpp
    temporal_filter.cpp
    zone_matrix_plot.cpp
  DEPS
    slowmark::core
    slowmark::sfa
    slowmark::landmarks
)
# The binary prior's particle set and random generator are part of the temporal filter's
# interface (localize/temporal_filter.h, localize/motion_model.h), so binary is linked PUBLIC.
target_link_libraries(slowmark_localize PUBLIC slowmark::binary PRIVATE ${OpenCV_LIBS})
