# Binary-code retrieval as a coarse prior (issue 6; ICRA 2010; docs/design.md §5 localize):
# GIST, semantic hashing (DBN of RBMs), LSH, the code index, binary maps, the particle filter,
# optical-flow motion bits, bit selection and the BinaryPrior facade used by the fusion.
# A library of its own (slowmark::binary) inside the localize layer; depends on core only
# (model files: core/model_folder.h).
slowmark_add_library(binary
  SOURCES
    binary_code.cpp
    binary_map.cpp
    binary_prior.cpp
    bit_selection.cpp
    code_index.cpp
    encoder_factory.cpp
    fast_random.cpp
    gist.cpp
    lsh.cpp
    optical_flow_motion.cpp
    particle_filter.cpp
    pose_particles.cpp
    rbm.cpp
  DEPS
    slowmark::core
)
# OpenCV's optical flow and image processing are used only inside the .cpp files.
target_link_libraries(slowmark_binary PRIVATE ${OpenCV_LIBS})
