nudge_add_module(config
  SOURCES reader.cpp
  PUBLIC_DEPS yaml-cpp)
