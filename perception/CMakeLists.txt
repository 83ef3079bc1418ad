strider_module(perception
  SOURCES src/scan_projector.cpp src/depth_summary.cpp src/plane_fit.cpp src/pose_history.cpp
          src/static_grid.cpp src/rolling_grid.cpp src/stream_map.cpp src/structure_detector.cpp
          src/structure_map.cpp src/occupancy_map.cpp src/keyframe_file.cpp src/stair_vision.cpp src/stair_classifier.cpp
          src/chunk_pipeline.cpp src/map_feed.cpp
          src/slam_grid.cpp src/scan_matcher.cpp src/pose_graph.cpp src/slam2d.cpp src/odom_filter.cpp src/map_localizer.cpp
  PUBLIC_DEPS strider::hal
  PRIVATE_DEPS opencv_core opencv_ml  # the stair SVMs: trained and read at init only
               strider_suitesparse)   # the pose graph's ordering and factorisation
# Touch every pixel of every RGB-D frame / every registered point. -fno-trapping-math as in
# nav/: nothing reads the floating-point exception flags, and GCC then vectorises a select.
set_source_files_properties(src/depth_summary.cpp src/stream_map.cpp src/rolling_grid.cpp
  src/scan_projector.cpp src/plane_fit.cpp src/structure_detector.cpp src/structure_map.cpp
  src/occupancy_map.cpp src/stair_vision.cpp
  src/slam_grid.cpp src/scan_matcher.cpp src/slam2d.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3;-fno-trapping-math>")
