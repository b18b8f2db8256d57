# urdfdom (BSD) reads URDF files in urdf.cpp; it stays a private dependency.
find_package(urdfdom REQUIRED)
nudge_add_module(model
  SOURCES model.cpp robots.cpp inverse.cpp urdf.cpp
  PUBLIC_DEPS nudge::math
  PRIVATE_DEPS urdfdom::urdfdom_model)
