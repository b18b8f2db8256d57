# MuJoCo slave tests (built when the physics module is).
if(NOT TARGET nudge_physics)
  return()
endif()
find_package(mujoco REQUIRED)
nudge_add_test(nudge_physics_tests
  SOURCES test_mjcf.cpp test_slave.cpp test_grasp.cpp test_table_cost.cpp test_render.cpp
  DEPS nudge::physics nudge::model mujoco::mujoco
  LABELS physics)
