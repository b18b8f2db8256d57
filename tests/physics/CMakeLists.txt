# MuJoCo slave tests (built when the physics module is).
if(NOT TARGET nudge_physics)
  return()
endif()
find_package(mujoco REQUIRED)
nudge_add_test(nudge_physics_tests
  SOURCES test_mjcf.cpp test_urdf_collision.cpp test_slave.cpp test_grasp.cpp test_table_cost.cpp test_render.cpp test_render_trial.cpp
  DEPS nudge::physics nudge::slaves nudge::model nudge::sim mujoco::mujoco nlohmann_json::nlohmann_json
  LABELS physics)
# `nudge render --trial` end to end runs the built binary.
if(TARGET nudge)
  target_compile_definitions(nudge_physics_tests PRIVATE NUDGE_BINARY="$<TARGET_FILE:nudge>")
  add_dependencies(nudge_physics_tests nudge)
endif()
# Any arm in MuJoCo (URDF chains): 8 whole trials of the UR5 and the Panda (~4 s; Release only).
nudge_add_test(nudge_physics_arm_tests
  SOURCES test_urdf_arms.cpp
  DEPS nudge::physics nudge::slaves nudge::model nudge::sim mujoco::mujoco
  LABELS physics slow)
