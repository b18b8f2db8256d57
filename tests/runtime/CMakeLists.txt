nudge_add_test(nudge_runtime_tests
  SOURCES test_lockfree.cpp test_loop.cpp test_object_sensor.cpp
  DEPS nudge::runtime nudge::control nudge::model
  LABELS runtime)
if(TARGET nudge_devices)
  nudge_add_test(nudge_runtime_threaded_tests
    SOURCES test_loop_threaded.cpp
    DEPS nudge::runtime nudge::devices nudge::control nudge::model
    LABELS runtime)
endif()
