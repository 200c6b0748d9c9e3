# The sfa layer (DESIGN.md §5): linear SFA, expansions, SFA nodes, hierarchical networks,
# regression to (x, y), Fourier features, model files. Depends on core only.
slowmark_add_library(sfa
  SOURCES
    expansion.cpp
    fourier.cpp
    hierarchy.cpp
    linear_sfa.cpp
    model_io.cpp
    parallel.cpp
    regression.cpp
    sfa_node.cpp
  DEPS
    slowmark::core
    Eigen3::Eigen
    ${OpenCV_LIBS}
    nlohmann_json::nlohmann_json
    Threads::Threads
)
