# The sfa layer (docs/design.md §5): linear SFA, expansions, SFA nodes, hierarchical networks,
# regression to (x, y), Fourier features. Depends on core only (model files: core/model_folder.h).
slowmark_add_library(sfa
  SOURCES
    expansion.cpp
    fourier.cpp
    hierarchy.cpp
    knn_regressor.cpp
    linear_sfa.cpp
    regression.cpp
    sfa_node.cpp
    simd_kernels.cpp
  DEPS
    slowmark::core
)
target_link_libraries(slowmark_sfa PRIVATE ${OpenCV_LIBS})

# SIMD kernels (simd_kernels.cpp): the covariance accumulation and the node products are
# about 2-3x faster with AVX2 + FMA than with the x86-64 baseline (SSE2) the rest of the build
# uses. Only simd_kernels.cpp gets the flags; it renames its private copy of Eigen (see the
# file) so no Eigen symbol compiled for AVX2 can be shared with the rest of the program, and
# it is used only when the CPU reports AVX2 and FMA at run time.
option(SLOWMARK_SFA_AVX2 "Compile the sfa layer's AVX2/FMA kernels (used when the CPU has them)" ON)
if(SLOWMARK_SFA_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-mavx2 -mfma" SLOWMARK_HAS_AVX2_FLAGS)
  if(SLOWMARK_HAS_AVX2_FLAGS)
    set_source_files_properties(simd_kernels.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
    target_compile_definitions(slowmark_sfa PRIVATE SLOWMARK_SFA_HAVE_AVX2=1)
  endif()
endif()
