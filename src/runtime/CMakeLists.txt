find_package(Threads REQUIRED)
nudge_add_module(runtime
  SOURCES loop_config.cpp loop_mode.cpp command_check.cpp slave_monitor.cpp loop.cpp timing.cpp rt_setup.cpp
  PUBLIC_DEPS nudge::hw nudge::control Threads::Threads)
