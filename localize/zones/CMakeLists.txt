# Bag-of-words zone recognition (issue 27; ICRA 2007; docs/zones.md): the three feature spaces
# (SIFT, local hue and grey-level histograms), χ² and L2 distances, an exact incremental
# nearest-word index (vantage-point trees by the logarithmic method), incremental dictionaries,
# two-stage voting, the zone model folder, and learning / evaluation over a recording.
# A library of its own (slowmark::zones) inside the localize layer; depends on core only.
slowmark_add_library(zones
  SOURCES
    dictionary.cpp
    distance.cpp
    voting.cpp
    word_index.cpp
    zone_features.cpp
    zone_model.cpp
    zone_session.cpp
  DEPS
    slowmark::core
)
# OpenCV's SIFT (features2d) and colour conversion are used only inside the .cpp files.
target_link_libraries(slowmark_zones PRIVATE ${OpenCV_LIBS})
