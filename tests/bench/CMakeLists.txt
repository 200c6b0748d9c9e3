# Tests of the bench scripts' definitions (the figures the targets are judged by), in Python like
# the scripts. setup.sh installs python3.
find_program(SLOWMARK_PYTHON3 python3 REQUIRED)
add_test(NAME BenchScripts.LandmarksAccuracyCounting
         COMMAND ${SLOWMARK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/landmarks_accuracy_counting_test.py)
add_test(NAME BenchScripts.LocalizeAccuracyVisibleDetection
         COMMAND ${SLOWMARK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/localize_accuracy_detection_test.py)
