nudge_add_test(nudge_control_tests
  SOURCES test_task.cpp test_coupling.cpp test_controller.cpp test_guard.cpp test_singularity.cpp test_redundancy.cpp test_no_alloc.cpp
  DEPS nudge::control
  LABELS control)
# The 5- and 6-DoF autonomy (approach_line, autonomous_grasp): an executable of its own, so it
# has its own allocation counter (alloc_counter.hpp goes into one source file per program).
nudge_add_test(nudge_control_autonomy_tests
  SOURCES test_autonomy_tasks.cpp
  DEPS nudge::control nudge::sim
  LABELS control)
