# Bag-of-words zones (issue 27; localize/zones/): distances, the exact word index, dictionaries,
# voting, the features, the model folder, and learning / evaluation over tiny synthetic
# recordings.
slowmark_add_test(slowmark_zones_tests
  SOURCES
    dictionary_test.cpp
    distance_test.cpp
    voting_test.cpp
    word_index_test.cpp
    zone_features_test.cpp
    zone_model_test.cpp
    zone_session_test.cpp
  DEPS
    slowmark::zones
)
target_link_libraries(slowmark_zones_tests PRIVATE ${OpenCV_LIBS})
