nudge_add_module(model
  SOURCES model.cpp robots.cpp inverse.cpp
  PUBLIC_DEPS nudge::math)
