strider_module(hal_scip
  SOURCES src/scip.cpp src/scip_scanner.cpp
  PUBLIC_DEPS strider::hal)
