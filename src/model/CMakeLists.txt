# urdfdom (BSD) reads URDF files in urdf.cpp; it stays a private dependency.
find_package(urdfdom REQUIRED)
# TinyXML (zlib licence; liburdfdom-dev depends on libtinyxml-dev): urdf.cpp reads <collision>
# itself, as urdfdom drops a malformed one with a log line and goes on.
find_path(NUDGE_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(NUDGE_TINYXML_LIBRARY tinyxml REQUIRED)
nudge_add_module(model
  SOURCES model.cpp robots.cpp inverse.cpp urdf.cpp
  PUBLIC_DEPS nudge::math
  PRIVATE_DEPS urdfdom::urdfdom_model ${NUDGE_TINYXML_LIBRARY})
target_include_directories(nudge_model PRIVATE ${NUDGE_TINYXML_INCLUDE_DIR})
