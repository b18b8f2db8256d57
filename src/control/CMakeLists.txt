nudge_add_module(control
  SOURCES task.cpp cost.cpp coupling.cpp master_dynamics.cpp command_guard.cpp controller.cpp condition.cpp
  PUBLIC_DEPS nudge::model nudge::config)
