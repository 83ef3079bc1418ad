strider_module(hal_jpeg
  SOURCES src/jpeg.cpp
  PUBLIC_DEPS strider::hal)
