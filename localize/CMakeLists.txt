slowmark_add_library(localize
  SOURCES
    estimates.cpp
    estimator.cpp
    evaluation.cpp
    fourier_sfa.cpp
    fusion.cpp
    landmark_sfa.cpp
    localization_model.cpp
    localizer.cpp
    pipeline.cpp
    plot.cpp
    report.cpp
    scaling.cpp
    sequences.cpp
    support.cpp
  DEPS
    slowmark::core
    slowmark::sfa
    slowmark::landmarks
)
# The binary prior is used by the pipeline's .cpp files only; no localize header includes it.
target_link_libraries(slowmark_localize PRIVATE slowmark::binary ${OpenCV_LIBS})
