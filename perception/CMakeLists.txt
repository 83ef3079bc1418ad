strider_module(perception
  SOURCES src/scan_projector.cpp src/depth_summary.cpp
  PUBLIC_DEPS strider::hal)
# Touches every pixel of every RGB-D frame.
set_source_files_properties(src/depth_summary.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
