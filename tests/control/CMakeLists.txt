nudge_add_test(nudge_control_tests
  SOURCES test_task.cpp test_coupling.cpp test_controller.cpp test_guard.cpp test_singularity.cpp test_redundancy.cpp test_no_alloc.cpp
  DEPS nudge::control
  LABELS control)
