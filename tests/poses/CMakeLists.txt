# Tests of the poses layer: similarity alignment, COLMAP model readers, TUM, import.
slowmark_add_test(slowmark_poses_tests
  SOURCES
    camera_spec_test.cpp
    colmap_model_test.cpp
    colmap_poses_test.cpp
    ground_plane_test.cpp
    odometry_alignment_test.cpp
    pose_file_test.cpp
    recording_import_test.cpp
    similarity_test.cpp
    tag_scale_test.cpp
    tum_test.cpp
  DEPS
    slowmark::poses
)
add_dependencies(slowmark_poses_tests slowmark)

# simulate -> COLMAP -> poses colmap, end to end (about a minute): a pipeline test.
slowmark_add_test(slowmark_poses_pipeline_tests
  SOURCES
    colmap_chain_test.cpp
  DEPS
    slowmark::poses
  LABELS pipeline
)
add_dependencies(slowmark_poses_pipeline_tests slowmark)
