# Speed benchmarks (Google Benchmark); built with -DSLOWMARK_BUILD_BENCH=ON.
# sfa: default 4-layer network, train on 5,000 and execute 1,000 views of 120 × 120;
# bench/sfa_mdp_speed.py runs the same network in MDP for the comparison in docs/results/sfa_speed.md.
add_executable(sfa_bench sfa_bench.cpp)
target_link_libraries(sfa_bench PRIVATE slowmark::sfa benchmark::benchmark)

# simgarden: frames per second of the garden simulator at the default panorama size.
add_executable(simgarden_bench simgarden_bench.cpp)
target_link_libraries(simgarden_bench PRIVATE slowmark::simgarden benchmark::benchmark)
add_executable(simgarden_tag_range simgarden_tag_range.cpp)
target_link_libraries(simgarden_tag_range PRIVATE slowmark::simgarden slowmark::anchors)

# binary-code prior (issue 6): lookup vs linear scan vs iterative sampling for 10^3..10^7 codes,
# particle-filter time per viewpoint, GIST/encoding; binary_experiments runs the ICRA 2010
# accuracy experiments on simulated recordings (bench/binary_experiments.sh).
add_executable(binary_bench binary_bench.cpp)
target_link_libraries(binary_bench PRIVATE slowmark::binary benchmark::benchmark)
add_executable(binary_experiments binary_experiments.cpp)
target_link_libraries(binary_experiments PRIVATE slowmark::binary)

# localize (issue 5): Fourier-SFA configurations on one mapping and one test recording.
add_executable(fourier_sfa_tuning fourier_sfa_tuning.cpp)
target_link_libraries(fourier_sfa_tuning PRIVATE slowmark::localize)
# localize (issue 5): landmark-SFA configurations on views cut at the simulator's truth boxes.
add_executable(landmark_sfa_tuning landmark_sfa_tuning.cpp)
target_link_libraries(landmark_sfa_tuning PRIVATE slowmark::localize)

# landmarks (issue 4): detection time per frame on one core, by stage (decoding, one HOG map,
# DetectBest); bench/detect_speed.sh times the whole command line.
add_executable(landmarks_bench landmarks_bench.cpp)
target_link_libraries(landmarks_bench PRIVATE slowmark::landmarks benchmark::benchmark)
# localize (issue 5): ridge against k-nearest-neighbour regressors on a mapped model's slow features.
add_executable(regressor_variants regressor_variants.cpp)
target_link_libraries(regressor_variants PRIVATE slowmark::localize)

# real photos (issue 23 §4): every AprilTag detection with its corners, for
# bench/apriltag_photos.py (anchors.csv keeps one row per (frame, id)).
add_executable(apriltag_photos_detect apriltag_photos_detect.cpp)
target_link_libraries(apriltag_photos_detect PRIVATE slowmark::anchors slowmark::core)

# localize (issue 26): the temporal filter's time per frame at its default particle count;
# bench/localize_filter.py runs the accuracy experiment into docs/results/localize_filter.md.
add_executable(localize_filter_bench localize_filter_bench.cpp)
target_link_libraries(localize_filter_bench PRIVATE slowmark::localize benchmark::benchmark)

# zones (issue 27): nearest-word search, tree against linear, 10^3..10^6 words; one image's and
# one decision's localization cost; bench/zones_accuracy.py runs it into docs/results/zones.md.
add_executable(zones_bench zones_bench.cpp)
target_link_libraries(zones_bench PRIVATE slowmark::zones benchmark::benchmark ${OpenCV_LIBS})
