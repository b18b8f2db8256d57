# MuJoCo physics slave. Optional: skipped (with a message) when NUDGE_WITH_MUJOCO is OFF or
# MuJoCo 2.2 (libmujoco-dev + libqhull-dev), EGL or libpng are missing.
if(NOT NUDGE_WITH_MUJOCO)
  message(STATUS "nudge physics: NUDGE_WITH_MUJOCO=OFF, MuJoCo slave not built")
  return()
endif()
find_package(mujoco QUIET)
if(NOT mujoco_FOUND)
  message(STATUS "nudge physics: MuJoCo not found (apt install libmujoco-dev libqhull-dev), MuJoCo slave not built")
  return()
endif()
find_package(OpenGL QUIET COMPONENTS EGL)
find_package(PNG QUIET)
if(NOT OpenGL_EGL_FOUND OR NOT PNG_FOUND)
  message(STATUS "nudge physics: needs libegl-dev and libpng-dev for offscreen rendering; MuJoCo slave not built")
  return()
endif()

# Implements hw::Slave; knows nothing of sim (the scene is mapped to PhysicsOptions in the
# slaves module).
nudge_add_module(physics
  SOURCES mjcf.cpp mujoco_slave.cpp mujoco_error.cpp table_cost.cpp render.cpp
  PUBLIC_DEPS nudge::hw nudge::model nudge::control
  PRIVATE_DEPS mujoco::mujoco OpenGL::EGL PNG::PNG)
message(STATUS "nudge physics: MuJoCo ${mujoco_VERSION} slave enabled")
