strider_module(nav
  SOURCES src/command_limiter.cpp src/route_follower.cpp src/safety_chain.cpp src/costmap.cpp
          src/global_planner.cpp src/dwa.cpp src/navigator.cpp src/semantic.cpp
  PUBLIC_DEPS strider::hal)
# Per-cell inner loops (inflation, search, trajectory scoring). -fno-trapping-math: nothing
# here reads the floating-point exception flags, and with them kept GCC computes no float
# under a condition, so a per-cell select (`lethal ? 0 : up + 1`) stays a scalar branch; the
# results are the same bits.
set_source_files_properties(src/costmap.cpp src/global_planner.cpp src/dwa.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3;-fno-trapping-math>")
