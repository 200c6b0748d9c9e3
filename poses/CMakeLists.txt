# The poses layer (docs/design.md §5): ground truth for real recordings. COLMAP runner and model
# readers, similarity alignment (Umeyama + RANSAC), ground-plane fit, TUM trajectories,
# import of a real camera's frames. Depends on core and anchors.
slowmark_add_library(poses
  SOURCES
    camera_spec.cpp
    colmap_model.cpp
    colmap_input.cpp
    colmap_mapping.cpp
    colmap_poses.cpp
    colmap_projection.cpp
    colmap_runner.cpp
    ground_plane.cpp
    odometry_alignment.cpp
    pose_file.cpp
    recording_import.cpp
    similarity.cpp
    tag_scale.cpp
    trajectory_compare.cpp
    text_lines.cpp
    tum.cpp
  DEPS
    slowmark::core
    slowmark::anchors
)
target_link_libraries(slowmark_poses PRIVATE ${OpenCV_LIBS})
