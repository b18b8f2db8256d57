find_package(Threads REQUIRED)
nudge_add_module(runtime
  SOURCES loop.cpp timing.cpp object_sensor.cpp rt_setup.cpp
  PUBLIC_DEPS nudge::control Threads::Threads)
