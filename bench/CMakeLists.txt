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
